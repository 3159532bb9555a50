/* test_video_cv.c — video and photo edges (db-builder/video_cv.cpp)
 * tested through tracemove-cv-probe, the module built as a command by
 * db-builder/video.mk, so this program links no OpenCV (the Makefile links
 * system tests with the core libraries only, as unit tests).
 *
 * The probe is looked for at $BUILD/tracemove-cv-probe (BUILD is set by
 * tests/run-tests; default build).  Absent: the tests skip with a message,
 * unless TRACEMOVE_REQUIRE_SHARED=1 and pkg-config finds opencv4 on a
 * native run, where a missing probe is a build mistake and fails.
 * The probe runs under $RUNNER when set (tests/run-tests passes it).
 * Checks: vtest.avi (OpenCV's pedestrian video, in ../shared/data) gives
 * ≥ 50 figures, several people and a tracked sequence; each PNG is 300×300
 * grey, mostly white, with a dark person-shaped edge set (edge fraction in
 * range, box taller than wide, ~80 % tall, centred); bad inputs give one
 * line naming the file.  Uses libpng (linked into every test). */
#include "tm_test.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define FIG 300

static char g_probe[1024];

/* 1 when the probe can run; otherwise skips (or fails, see the header). */
static int need_probe(void)
{
    const char *b = getenv("BUILD");
    snprintf(g_probe, sizeof g_probe, "%s/tracemove-cv-probe", b && *b ? b : "build");
    if (access(g_probe, X_OK) == 0) return 1;
    const char *runner = getenv("RUNNER");
    int native = !(runner && *runner);   /* the probe is a host tool */
    if (native && tm_test_require_shared() &&
        system("pkg-config --exists opencv4 >/dev/null 2>&1") == 0)
        fail_msg("%s is missing although OpenCV is installed: build it "
                 "(make cv-probe) before the tests", g_probe);
    print_message("skipped: %s is not built (needs OpenCV 4, package "
                  "libopencv-dev)\n", g_probe);
    skip();
    return 0;
}

/* Runs the probe with args, stdout and stderr to files in dir; returns
 * its exit status. */
static int run_probe(const char *args, const char *dir)
{
    char cmd[8192];
    /* Under a cross build's RUNNER (qemu) the probe, if any, is a board
     * binary too. */
    const char *runner = getenv("RUNNER");
    snprintf(cmd, sizeof cmd, "%s '%s' %s >'%s/out.txt' 2>'%s/err.txt'",
             runner ? runner : "", g_probe, args, dir, dir);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* The lines of a small text file into buf; returns the line count. */
static int read_lines(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t len = fread(buf, 1, n - 1, f);
    fclose(f);
    buf[len] = 0;
    int lines = 0;
    for (size_t i = 0; i < len; i++) lines += buf[i] == '\n';
    if (len && buf[len - 1] != '\n') lines++;
    return lines;
}

static int read_png(const char *path, uint8_t *px, int *w, int *h, int *fmt_grey)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path)) return -1;
    *w = (int)im.width;
    *h = (int)im.height;
    *fmt_grey = (im.format & PNG_FORMAT_FLAG_COLOR) == 0;
    if (*w != FIG || *h != FIG) { png_image_free(&im); return 0; }
    im.format = PNG_FORMAT_GRAY;
    if (!png_image_finish_read(&im, NULL, px, FIG, NULL)) return -1;
    return 1;
}

typedef struct {
    double white, ink;            /* fractions: > 200, < 128 */
    int x0, y0, x1, y1;           /* box of the ink */
} fig_stats_t;

static void fig_measure(const uint8_t *px, fig_stats_t *s)
{
    int white = 0, ink = 0;
    s->x0 = FIG; s->y0 = FIG; s->x1 = -1; s->y1 = -1;
    for (int y = 0; y < FIG; y++)
        for (int x = 0; x < FIG; x++) {
            uint8_t v = px[y * FIG + x];
            white += v > 200;
            if (v < 128) {
                ink++;
                if (x < s->x0) s->x0 = x;
                if (x > s->x1) s->x1 = x;
                if (y < s->y0) s->y0 = y;
                if (y > s->y1) s->y1 = y;
            }
        }
    s->white = white / (double)(FIG * FIG);
    s->ink = ink / (double)(FIG * FIG);
}

static void test_vtest_figures(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    if (!need_probe()) return;
    const char *video = tm_test_shared_path("images/opencv/vtest.avi");
    const char *dir = tm_test_tmpdir("cv");
    assert_non_null(dir);
    char args[3072], figs[2048];
    snprintf(figs, sizeof figs, "%s/figs", dir);
    /* The first 600 figures (about 330 of the 795 frames) keep it quick. */
    snprintf(args, sizeof args, "video '%s' '%s' --max 600", video, figs);
    int rc = run_probe(args, dir);
    static char out[1 << 16];
    char path[2300];
    snprintf(path, sizeof path, "%s/err.txt", dir);
    if (rc != 0) {
        read_lines(path, out, sizeof out);
        fail_msg("probe failed (%d): %s", rc, out);
    }
    snprintf(path, sizeof path, "%s/out.txt", dir);
    int lines = read_lines(path, out, sizeof out);
    int n = 0, frames = 0;
    const char *last = strrchr(out, '\n');
    while (last && last > out && last[-1] != '\n' && last[-1]) last--;
    assert_int_equal(sscanf(last ? last : out, "%d figures from %d frames", &n, &frames), 2);
    print_message("vtest.avi: %d figures from %d frames\n", n, frames);
    assert_true(n >= 50);
    assert_int_equal(lines, n + 1);

    /* People and sequences: blob ids over the figure lines. */
    int count[4096] = {0}, ids = 0, longest = 0;
    for (const char *p = out; (p = strstr(p, " blob ")); p++) {
        int id = atoi(p + 6);
        if (id <= 0 || id >= 4096) continue;
        if (count[id]++ == 0) ids++;
        if (count[id] > longest) longest = count[id];
    }
    print_message("%d tracks, the longest %d figures\n", ids, longest);
    assert_true(ids >= 5);
    assert_true(longest >= 10);

    /* Every figure: the database frame and a person-shaped edge set.  A few
     * odd ones (a person half hidden by the lamp post) may miss a bound;
     * 90 % must meet all. */
    static uint8_t px[FIG * FIG];
    int good = 0;
    for (int i = 1; i <= n; i++) {
        snprintf(path, sizeof path, "%s/fig-%04d.png", figs, i);
        int w, h, grey;
        int r = read_png(path, px, &w, &h, &grey);
        assert_int_not_equal(r, -1);
        assert_int_equal(w, FIG);
        assert_int_equal(h, FIG);
        assert_true(grey);
        fig_stats_t s;
        fig_measure(px, &s);
        int bw = s.x1 - s.x0 + 1, bh = s.y1 - s.y0 + 1;
        double cx = (s.x0 + s.x1) / 2.0, cy = (s.y0 + s.y1) / 2.0;
        int ok = s.white > 0.85 && s.ink > 0.005 && s.ink < 0.12 &&
                 bh > bw && bh >= 0.65 * FIG && bh <= 0.92 * FIG &&
                 cx > 0.35 * FIG && cx < 0.65 * FIG && cy > 0.4 * FIG && cy < 0.6 * FIG;
        if (!ok && n - good > n / 10)
            print_message("fig-%04d: white %.2f ink %.3f box %dx%d at %.0f,%.0f\n",
                          i, s.white, s.ink, bw, bh, cx, cy);
        good += ok;
    }
    print_message("%d of %d figures pass every shape check\n", good, n);
    assert_true(good >= n * 9 / 10);
}

static void test_photo(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    if (!need_probe()) return;
    const char *dir = tm_test_tmpdir("cvphoto");
    assert_non_null(dir);
    char args[3072], png[1100];
    static uint8_t px[FIG * FIG];
    snprintf(png, sizeof png, "%s/photo.png", dir);
    /* Whole photo, then the crop of the left player (a person's box). */
    const char *crops[] = { "", "--crop 20,60,170,420" };
    for (int k = 0; k < 2; k++) {
        snprintf(args, sizeof args, "photo '%s' '%s' %s",
                 tm_test_shared_path("images/opencv/basketball1.png"), png, crops[k]);
        assert_int_equal(run_probe(args, dir), 0);
        int w, h, grey;
        assert_int_equal(read_png(png, px, &w, &h, &grey), 1);
        fig_stats_t s;
        fig_measure(px, &s);
        print_message("basketball1 %s: white %.2f ink %.3f\n", k ? "crop" : "whole", s.white, s.ink);
        assert_true(s.white > 0.7);
        assert_true(s.ink > 0.005 && s.ink < 0.25);
    }
}

/* One line on stderr, naming the file; exit status 1. */
static void expect_one_line_error(const char *args, const char *dir, const char *name)
{
    assert_int_equal(run_probe(args, dir), 1);
    char path[1100], err[4096];
    snprintf(path, sizeof path, "%s/err.txt", dir);
    int lines = read_lines(path, err, sizeof err);
    print_message("%s", err);
    assert_int_equal(lines, 1);
    assert_non_null(strstr(err, name));
}

static void test_bad_inputs(void **state)
{
    (void)state;
    if (!need_probe()) return;
    const char *d = tm_test_tmpdir("cvbad");
    assert_non_null(d);
    char dir[1024], args[4096], file[1100];
    snprintf(dir, sizeof dir, "%s", d);

    snprintf(args, sizeof args, "video '%s/nope.avi' '%s/o'", dir, dir);
    expect_one_line_error(args, dir, "nope.avi");

    /* Text that calls itself a video; an empty file (zero frames). */
    snprintf(file, sizeof file, "%s/text.avi", dir);
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fputs("this is not a video\n", f);
    fclose(f);
    snprintf(args, sizeof args, "video '%s' '%s/o'", file, dir);
    expect_one_line_error(args, dir, "text.avi");
    snprintf(file, sizeof file, "%s/empty.avi", dir);
    f = fopen(file, "w");
    assert_non_null(f);
    fclose(f);
    snprintf(args, sizeof args, "video '%s' '%s/o'", file, dir);
    expect_one_line_error(args, dir, "empty.avi");

    snprintf(args, sizeof args, "photo '%s/nope.png' '%s/o.png'", dir, dir);
    expect_one_line_error(args, dir, "nope.png");
    snprintf(args, sizeof args, "photo '%s/text.avi' '%s/o.png'", dir, dir);
    expect_one_line_error(args, dir, "text.avi");

    /* A 20000-pixel-wide PNG is refused as an absurd size. */
    snprintf(file, sizeof file, "%s/wide.png", dir);
    {
        png_image im;
        memset(&im, 0, sizeof im);
        im.version = PNG_IMAGE_VERSION;
        im.width = 20000;
        im.height = 1;
        im.format = PNG_FORMAT_GRAY;
        static uint8_t row[20000];
        assert_true(png_image_write_to_file(&im, file, 0, row, 0, NULL));
    }
    snprintf(args, sizeof args, "photo '%s' '%s/o.png'", file, dir);
    expect_one_line_error(args, dir, "wide.png");

    /* A crop outside the photo. */
    TM_NEED_SHARED_DATA();
    snprintf(args, sizeof args, "photo '%s' '%s/o.png' --crop 600,400,200,300",
             tm_test_shared_path("images/opencv/basketball1.png"), dir);
    expect_one_line_error(args, dir, "basketball1.png");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vtest_figures),
        cmocka_unit_test(test_photo),
        cmocka_unit_test(test_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
