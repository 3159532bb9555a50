/* test_board.c — the board's install: board/install.sh stages every file
 * into a temporary DESTDIR (binary, database, unit, udev rule, settings,
 * export folder) and keeps an operator's edited settings; systemd-analyze
 * verify accepts the unit; the shipped settings file parses cleanly. */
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

static void test_shipped_settings_parse(void **st)
{
    (void)st;
    tm_settings_t s;
    char err[600];
    tm_settings_defaults(&s);
    assert_int_equal(tm_settings_load(&s, "board/tracemove.conf", 0, err, sizeof err), 0);
    assert_true(s.kiosk);
    assert_string_equal(s.export_folder, "/media/tracemove-export");
    /* and a bad line is named */
    const char bad[] = "fps = 12\nkiosk = perhaps\n";
    assert_int_equal(tm_settings_parse(&s, bad, sizeof bad - 1, "x.conf", err, sizeof err), 1);
    assert_non_null(strstr(err, "x.conf:2:"));
    assert_non_null(strstr(err, "kiosk"));
    const char relative[] = "export_folder = usb\n";
    assert_int_equal(tm_settings_parse(&s, relative, sizeof relative - 1, "y.conf", err, sizeof err), 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_install_into_destdir),
        cmocka_unit_test(test_unit_verifies),
        cmocka_unit_test(test_shipped_settings_parse),
    };
    return cmocka_run_group_tests_name("board", tests, NULL, NULL);
}
