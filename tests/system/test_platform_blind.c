/* test_platform_blind.c — app/ stays platform-blind (style.md §1): an SDL,
 * libevdev or OpenCV include in a file under app/ stops `make`, naming the
 * file, even when the include is hidden behind a macro; a file with only
 * libc includes builds.
 *
 * Two things in the Makefile make it so: the $(PLATFORM_BLIND) stamp,
 * which greps app/ for a direct include of a platform header by name and
 * fails with the file and line, and the $(BUILD)/app/%.o rule, which
 * compiles app/ without the platform libraries' -I flags (so an indirect
 * include does not compile either).  The test runs the real Makefile on a
 * copy: the Makefile, app/ and the makefiles it includes (the .mk files of
 * db-builder/, tests/eval/ and tests/bench/, and tests/robust.mk) go into a
 * folder made by mkdtemp under /tmp, with $BUILD/.deps.mk (BUILD defaults to "build")
 * in its build folder so no package check runs.  For each probe it writes
 * app/ui/probe_platform.c and runs
 *     make -s -C TMP BUILD=TMP/build TMP/build/.platform-blind TMP/build/app/ui/probe_platform.o
 * The folder is removed at the end.  Skipped with a message when make is
 * not installed.  Under a cross build (RUNNER set, running under qemu) the
 * same holds: the test only runs the host's make and compiler, with the
 * caller's make variables cleared. */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <utime.h>

static char g_tmp[256];      /* the copy; "" when the set-up did not make it */
static int g_have_make;

static int run(const char *cmd)
{
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* Sets path's times an hour back, so the copied .deps.mk is newer than
 * every makefile it depends on and make does not remake it. */
static void age(const char *path)
{
    struct utimbuf t;
    t.actime = t.modtime = time(NULL) - 3600;
    utime(path, &t);
}

static int setup(void **state)
{
    (void)state;
    g_have_make = run("command -v make >/dev/null 2>&1") == 0;
    if (!g_have_make) return 0;
    snprintf(g_tmp, sizeof g_tmp, "/tmp/tracemove-platform-blind-XXXXXX");
    if (!mkdtemp(g_tmp)) {
        g_tmp[0] = 0;
        return -1;
    }
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "set -e; cp Makefile '%s/'; cp -R app '%s/app'; "
             "mkdir -p '%s/db-builder' '%s/tests/eval' '%s/tests/bench' '%s/build'; "
             "cp db-builder/*.mk '%s/db-builder/'; cp tests/eval/*.mk '%s/tests/eval/'; "
             "cp tests/bench/*.mk '%s/tests/bench/'; cp tests/robust.mk '%s/tests/'",
             g_tmp, g_tmp, g_tmp, g_tmp, g_tmp, g_tmp, g_tmp, g_tmp, g_tmp, g_tmp);
    if (run(cmd) != 0) return -1;
    /* every copied makefile an hour old, the package stamp new */
    snprintf(cmd, sizeof cmd, "%s/Makefile", g_tmp);
    age(cmd);
    const char *mk[] = { "db-builder/db.mk", "db-builder/video.mk", "tests/eval/eval.mk",
                         "tests/eval/moving.mk", "tests/bench/bench.mk", "tests/robust.mk" };
    for (unsigned i = 0; i < sizeof mk / sizeof mk[0]; i++) {
        snprintf(cmd, sizeof cmd, "%s/%s", g_tmp, mk[i]);
        age(cmd);
    }
    const char *b = getenv("BUILD");
    char deps[700];
    snprintf(deps, sizeof deps, "%s/.deps.mk", b && *b ? b : "build");
    snprintf(cmd, sizeof cmd, "%s/build/.deps.mk", g_tmp);
    FILE *out = fopen(cmd, "w");
    if (!out) return -1;
    FILE *in = fopen(deps, "r");
    if (in) {
        char buf[4096];
        size_t n;
        while ((n = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, n, out);
        fclose(in);
    } else {
        /* a build folder without the stamp: the same one-line makefile */
        fputs("# packages checked\n", out);
    }
    fclose(out);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    if (g_tmp[0] && strncmp(g_tmp, "/tmp/tracemove-platform-blind-", 30) == 0) {
        char cmd[400];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_tmp);
        run(cmd);
    }
    return 0;
}

/* Writes app/ui/probe_platform.c with include_line and a trivial function,
 * runs the two targets, returns make's exit status with its output in out. */
static int probe(const char *include_line, char *out, size_t len)
{
    char path[512], cmd[2048];
    /* fresh each time: no stamp or object left from the previous probe */
    snprintf(path, sizeof path, "%s/build/.platform-blind", g_tmp);
    unlink(path);
    snprintf(path, sizeof path, "%s/build/app/ui/probe_platform.o", g_tmp);
    unlink(path);
    snprintf(path, sizeof path, "%s/app/ui/probe_platform.c", g_tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "/* probe_platform.c — written by test_platform_blind */\n%s\n"
               "int tm_probe_platform(void);\nint tm_probe_platform(void) { return 1; }\n",
            include_line);
    fclose(f);
    snprintf(cmd, sizeof cmd,
             "env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u CROSS_COMPILE -u BUILD "
             "make -s -C '%s' BUILD='%s/build' '%s/build/.platform-blind' "
             "'%s/build/app/ui/probe_platform.o' > '%s/make.out' 2>&1",
             g_tmp, g_tmp, g_tmp, g_tmp, g_tmp);
    int rc = run(cmd);
    snprintf(path, sizeof path, "%s/make.out", g_tmp);
    out[0] = 0;
    f = fopen(path, "r");
    if (f) {
        size_t n = fread(out, 1, len - 1, f);
        out[n] = 0;
        fclose(f);
    }
    return rc;
}

static void need_make(void)
{
    if (!g_have_make) {
        print_message("skipped: make is not installed\n");
        skip();
    }
    assert_true(g_tmp[0] != 0);
}

static void expect_refused(const char *include_line)
{
    need_make();
    static char out[16384];
    int rc = probe(include_line, out, sizeof out);
    if (rc == 0) fail_msg("make accepted app/ui/probe_platform.c with %s:\n%s", include_line, out);
    if (!strstr(out, "app/ui/probe_platform.c"))
        fail_msg("make refused %s without naming the file:\n%s", include_line, out);
}

static void test_sdl_include_breaks_make(void **state)
{
    (void)state;
    expect_refused("#include <SDL.h>");
}

static void test_sdl2_include_breaks_make(void **state)
{
    (void)state;
    expect_refused("#include <SDL2/SDL.h>");
}

static void test_libevdev_include_breaks_make(void **state)
{
    (void)state;
    expect_refused("#include <libevdev/libevdev.h>");
}

static void test_opencv_include_breaks_make(void **state)
{
    (void)state;
    expect_refused("#include <opencv2/core.hpp>");
}

/* An include the grep cannot see (through a macro) still fails: app/ is
 * compiled without libevdev's -I flag, so the compiler names the file. */
static void test_indirect_include_does_not_compile(void **state)
{
    (void)state;
    expect_refused("#define TM_PROBE_HEADER <libevdev/libevdev.h>\n#include TM_PROBE_HEADER");
}

/* The control: a probe with only libc builds, so the refusals above are
 * the includes' doing, not a broken copy. */
static void test_plain_probe_builds(void **state)
{
    (void)state;
    need_make();
    static char out[16384];
    int rc = probe("#include <stdio.h>", out, sizeof out);
    if (rc != 0) fail_msg("make refused a probe with only <stdio.h> (exit %d):\n%s", rc, out);
    char path[512];
    struct stat st;
    snprintf(path, sizeof path, "%s/build/app/ui/probe_platform.o", g_tmp);
    assert_int_equal(stat(path, &st), 0);
    snprintf(path, sizeof path, "%s/build/.platform-blind", g_tmp);
    assert_int_equal(stat(path, &st), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plain_probe_builds),
        cmocka_unit_test(test_sdl_include_breaks_make),
        cmocka_unit_test(test_sdl2_include_breaks_make),
        cmocka_unit_test(test_libevdev_include_breaks_make),
        cmocka_unit_test(test_opencv_include_breaks_make),
        cmocka_unit_test(test_indirect_include_does_not_compile),
    };
    return cmocka_run_group_tests_name("platform_blind", tests, setup, teardown);
}
