/* test_board.c — the board's install: board/install.sh stages every file
 * into a temporary DESTDIR (binary, database, unit, udev rule, settings,
 * export folder) and keeps an operator's edited settings; systemd-analyze
 * verify accepts the unit and its offline security exposure is at most 2.0
 * (both skipped without systemd-analyze).  Runs
 * board/install.sh through sh; the settings file's own parsing is
 * tests/unit/test_settings.c. */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ui/settings.h"

static int exists(const char *root, const char *rel, int want_exec)
{
    char p[1200];
    struct stat st;
    snprintf(p, sizeof p, "%s%s", root, rel);
    if (stat(p, &st) != 0) return 0;
    return !want_exec || (st.st_mode & 0111);
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void test_install_into_destdir(void **st)
{
    (void)st;
    const char *dest = tm_test_tmpdir("destdir");
    char cmd[2000], bin[700], conf[900];
    /* any executable stands in for the app here: the script copies it */
    snprintf(bin, sizeof bin, "%s/fake-tracemove", dest);
    FILE *f = fopen(bin, "w");
    fputs("#!/bin/sh\nexit 0\n", f);
    fclose(f);
    chmod(bin, 0755);
    snprintf(cmd, sizeof cmd, "DESTDIR='%s/root' BIN='%s' DB=/nonexistent sh board/install.sh >/dev/null", dest, bin);
    assert_int_equal(run(cmd), 0);
    char root[700];
    snprintf(root, sizeof root, "%s/root", dest);
    assert_true(exists(root, "/usr/bin/tracemove", 1));
    assert_true(exists(root, "/etc/systemd/system/tracemove.service", 0));
    assert_true(exists(root, "/etc/udev/rules.d/70-tracemove-pen.rules", 0));
    assert_true(exists(root, "/etc/tracemove/tracemove.conf", 0));
    assert_true(exists(root, "/media/tracemove-export", 0));
    /* a second install keeps the operator's settings */
    snprintf(conf, sizeof conf, "%s/etc/tracemove/tracemove.conf", root);
    f = fopen(conf, "a");
    fputs("fps = 8\n", f);
    fclose(f);
    assert_int_equal(run(cmd), 0);
    tm_settings_t s;
    char err[600];
    tm_settings_defaults(&s);
    assert_int_equal(tm_settings_load(&s, conf, 0, err, sizeof err), 0);
    assert_int_equal(s.fps, 8);
    assert_true(exists(root, "/etc/tracemove/tracemove.conf.dist", 0));
}

static void test_unit_verifies(void **st)
{
    (void)st;
    if (run("command -v systemd-analyze >/dev/null") != 0) {
        print_message("skipped: systemd-analyze is not installed\n");
        skip();
    }
    /* verify checks that ExecStart exists: point it at a stand-in binary */
    const char *dir = tm_test_tmpdir("unit");
    char cmd[2000];
    snprintf(cmd, sizeof cmd,
             "cp /bin/true '%s/tracemove' && sed 's|^ExecStart=/usr/bin/tracemove|ExecStart=%s/tracemove|' "
             "board/tracemove.service > '%s/tracemove.service' && "
             "systemd-analyze verify '%s/tracemove.service' > '%s/out' 2>&1; rc=$?; cat '%s/out'; exit $rc",
             dir, dir, dir, dir, dir, dir);
    assert_int_equal(run(cmd), 0);
}

/* The unit's sandbox: systemd-analyze's offline security score of the
 * staged unit is at most 2.0 (the pen, DRM and the state folder stay
 * reachable: DeviceAllow char-input/char-drm, StateDirectory). */
static void test_unit_exposure(void **st)
{
    (void)st;
    if (run("command -v systemd-analyze >/dev/null") != 0) {
        print_message("skipped: systemd-analyze is not installed\n");
        skip();
    }
    const char *dir = tm_test_tmpdir("unit-security");
    char cmd[2000], out[1200];
    snprintf(out, sizeof out, "%s/security", dir);
    snprintf(cmd, sizeof cmd,
             "cp board/tracemove.service '%s/tracemove.service' && "
             "systemd-analyze security --offline=yes '%s/tracemove.service' > '%s' 2>&1", dir, dir, out);
    run(cmd);
    FILE *f = fopen(out, "r");
    assert_non_null(f);
    char line[512];
    double level = -1;
    while (fgets(line, sizeof line, f)) {
        const char *k = strstr(line, "Overall exposure level for tracemove.service: ");
        if (k) level = atof(k + strlen("Overall exposure level for tracemove.service: "));
    }
    fclose(f);
    if (level < 0) fail_msg("systemd-analyze security printed no exposure level (see %s)", out);
    print_message("exposure %.1f\n", level);
    assert_true(level <= 2.0);
    /* the device ACL names the pen and the display, the unit keeps its state folder */
    snprintf(cmd, sizeof cmd, "grep -q '^DeviceAllow=char-input rw' board/tracemove.service && "
             "grep -q '^DeviceAllow=char-drm rw' board/tracemove.service && "
             "grep -q '^StateDirectory=tracemove' board/tracemove.service && "
             "! grep -q '^PrivateDevices=yes' board/tracemove.service");
    assert_int_equal(run(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_install_into_destdir),
        cmocka_unit_test(test_unit_verifies),
        cmocka_unit_test(test_unit_exposure),
    };
    return cmocka_run_group_tests_name("board", tests, NULL, NULL);
}
