/* test_settings.c — the station's configuration file (app/ui/settings.c):
 * the shipped board/tracemove.conf parses cleanly; every key reads its
 * documented values; a bad line is refused with one sentence naming the
 * file and the line, counted, and leaves that key at its value; a missing
 * file is fine only when allowed. */
#include "tm_test.h"

#include <stdio.h>
#include <string.h>

#include "ui/settings.h"

static int parse(tm_settings_t *s, const char *text, char *err, size_t len)
{
    return tm_settings_parse(s, text, strlen(text), "t.conf", err, len);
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

/* Every key with a good value, and comments, blank lines, spaces. */
static void test_every_key(void **st)
{
    (void)st;
    tm_settings_t s;
    char err[600];
    tm_settings_defaults(&s);
    assert_int_equal(s.fps, TM_DEFAULT_FPS);
    assert_int_equal(s.export_size, 600);
    const char text[] =
        "# a comment\n"
        "\n"
        "database = /srv/tm/db.tmdb\n"
        "export_folder=/media/usb\n"
        "session =   /var/lib/tm/s.tmsn  \r\n"
        "idle_timeout = 45\n"
        "attract_time = 0\n"
        "idle_export = no\n"
        "fps = 24\n"
        "pen_rotation = 270\n"
        "kiosk = on\n"
        "live_hint = true\n"
        "export_size = 2048\n"
        "pen_area = 0.1, 0.2, 0.9, 0.75\n";
    assert_int_equal(parse(&s, text, err, sizeof err), 0);
    assert_string_equal(err, "");
    assert_string_equal(s.database, "/srv/tm/db.tmdb");
    assert_string_equal(s.export_folder, "/media/usb");
    assert_string_equal(s.session, "/var/lib/tm/s.tmsn");
    assert_int_equal(s.idle_timeout_s, 45);
    assert_int_equal(s.attract_s, 0);
    assert_int_equal(s.idle_export, 0);
    assert_int_equal(s.fps, 24);
    assert_int_equal(s.pen_rotation, 270);
    assert_int_equal(s.kiosk, 1);
    assert_int_equal(s.live_hint, 1);
    assert_int_equal(s.export_size, 2048);
    assert_true(s.pen_area[0] == 0.1f && s.pen_area[1] == 0.2f);
    assert_true(s.pen_area[2] == 0.9f && s.pen_area[3] == 0.75f);
}

/* Out-of-range and malformed values: each one is a problem, the first is
 * named with its line, and the key keeps the value it had. */
static void test_bad_values_counted(void **st)
{
    (void)st;
    tm_settings_t s;
    char err[2000];
    tm_settings_defaults(&s);
    const char text[] =
        "fps = 0\n"                    /* 1: below 1 */
        "fps = 61\n"                   /* 2: above 60 */
        "pen_rotation = 45\n"          /* 3: not a quarter turn */
        "idle_timeout = 9\n"           /* 4: below 10 s */
        "export_size = 64px\n"         /* 5: trailing text */
        "pen_area = 0.5, 0, 0.5, 1\n"  /* 6: x0 = x1 */
        "pen_area = nan, 0, 1, 1\n"    /* 7: NaN */
        "colour = red\n"               /* 8: unknown key */
        "just words\n"                 /* 9: no '=' */
        "fps = 30\n";                  /* good */
    assert_int_equal(parse(&s, text, err, sizeof err), 9);
    /* every bad line, each with its number, one sentence a line */
    assert_string_equal(err,
        "t.conf:1: \"fps\" needs a frame rate from 1 to 60.\n"
        "t.conf:2: \"fps\" needs a frame rate from 1 to 60.\n"
        "t.conf:3: \"pen_rotation\" needs 0, 90, 180 or 270.\n"
        "t.conf:4: \"idle_timeout\" needs seconds from 10 to 86400.\n"
        "t.conf:5: \"export_size\" needs pixels from 64 to 2048.\n"
        "t.conf:6: \"pen_area\" needs x0,y0,x1,y1 as fractions of the screen, x0 < x1, y0 < y1.\n"
        "t.conf:7: \"pen_area\" needs x0,y0,x1,y1 as fractions of the screen, x0 < x1, y0 < y1.\n"
        "t.conf:8: \"colour\" is not a setting TraceMove knows.\n"
        "t.conf:9: \"just words\" is not of the form key = value.");
    assert_int_equal(s.fps, 30);
    assert_int_equal(s.pen_rotation, 0);
    assert_int_equal(s.idle_timeout_s, 120);
    assert_int_equal(s.export_size, 600);
    assert_true(s.pen_area[0] == 0 && s.pen_area[2] == 1);
    assert_int_equal(parse(&s, "colour = red\n", err, sizeof err), 1);
    assert_string_equal(err, "t.conf:1: \"colour\" is not a setting TraceMove knows.");
    assert_int_equal(parse(&s, "\n\njust words\n", err, sizeof err), 1);
    assert_string_equal(err, "t.conf:3: \"just words\" is not of the form key = value.");
}

static void test_missing_file(void **st)
{
    (void)st;
    tm_settings_t s;
    char err[600];
    tm_settings_defaults(&s);
    const char *dir = tm_test_tmpdir("settings");
    char path[1200];
    snprintf(path, sizeof path, "%s/none.conf", dir);
    assert_int_equal(tm_settings_load(&s, path, 1, err, sizeof err), 0);
    assert_string_equal(err, "");
    assert_int_equal(tm_settings_load(&s, path, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "The settings file "));
    assert_non_null(strstr(err, "none.conf cannot be read"));
}

/* The odd files an operator's editor or a USB stick brings. */
static void test_odd_files(void **st)
{
    (void)st;
    tm_settings_t s;
    char err[2000];
    tm_settings_defaults(&s);
    /* a UTF-8 byte-order mark before the first key */
    assert_int_equal(parse(&s, "\xef\xbb\xbf" "fps = 24\n", err, sizeof err), 0);
    assert_int_equal(s.fps, 24);
    /* a NUL byte inside a line */
    static const char nul[] = "fps = 2\0" "5\nkiosk = yes\n";
    assert_int_equal(tm_settings_parse(&s, nul, sizeof nul - 1, "t.conf", err, sizeof err), 1);
    assert_string_equal(err, "t.conf:1: \"fps = 25\" holds a NUL byte (is this a text file?).");
    assert_int_equal(s.fps, 24);
    assert_int_equal(s.kiosk, 1);
    /* a 512-character absolute path: too long, not "not absolute" */
    char text[1200], want[300];
    int n = snprintf(text, sizeof text, "session = /");
    memset(text + n, 'a', 511);
    snprintf(text + n + 511, sizeof text - (size_t)n - 511, "\n");
    assert_int_equal(parse(&s, text, err, sizeof err), 1);
    snprintf(want, sizeof want, "t.conf:1: \"session\" is a path of 512 bytes, longer than the %d a path may have.",
             TM_PATH_MAX - 1);
    assert_string_equal(err, want);
    /* a line longer than any setting */
    memset(text, 'x', 700);
    snprintf(text + 700, 10, "\n");
    assert_int_equal(parse(&s, text, err, sizeof err), 1);
    assert_non_null(strstr(err, "t.conf:1: \"xxxx"));
    assert_non_null(strstr(err, "\" is longer than 575 characters and was not read."));
    /* screen_rotation is not read: said so, with what to do instead */
    assert_int_equal(parse(&s, "screen_rotation = 90\n", err, sizeof err), 1);
    assert_string_equal(err, "t.conf:1: \"screen_rotation\" is not a setting TraceMove has: turn the screen with "
                             "the display's own settings and the pen with pen_rotation.");
    /* --config naming a folder */
    const char *dir = tm_test_tmpdir("settings-dir");
    assert_int_equal(tm_settings_load(&s, dir, 0, err, sizeof err), -1);
    snprintf(want, sizeof want, "The settings file %s is a folder, not a file; it was not used.", dir);
    assert_string_equal(err, want);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_settings_parse),
        cmocka_unit_test(test_every_key),
        cmocka_unit_test(test_bad_values_counted),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_odd_files),
    };
    return cmocka_run_group_tests_name("settings", tests, NULL, NULL);
}
