/* fuzz_settings.c — libFuzzer target for the settings file parser
 * (app/ui/settings.c tm_settings_parse): the station reads this file at every
 * boot, and an operator may have edited it by hand.  Whatever the bytes,
 * the parse ends, every value it keeps is inside the range the setting
 * documents (board/tracemove.conf), paths are terminated and absolute, and
 * a refused line gives a sentence naming the file.  Builds without
 * libFuzzer through tests/fuzz/replay_main.c. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ui/settings.h"

static void check_path(const char *p)
{
    size_t n = strnlen(p, TM_PATH_MAX);
    if (n == TM_PATH_MAX) abort();            /* unterminated */
    if (n && p[0] != '/') abort();            /* relative paths are refused */
}

static void check_rotation(int r)
{
    if (r < 0 || r > 270 || r % 90) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    tm_settings_t s;
    char err[300];
    tm_settings_defaults(&s);
    int problems = tm_settings_parse(&s, (const char *)data, size, "fuzz.conf", err, sizeof err);
    if (problems < 0) abort();                /* -1 is for unreadable files only */
    if (problems > 0 && !strstr(err, "fuzz.conf")) abort();
    if (problems == 0 && err[0]) abort();
    check_path(s.database);
    check_path(s.export_folder);
    check_path(s.session);
    if (s.idle_timeout_s < 10 || s.idle_timeout_s > 86400) abort();
    if (s.attract_s < 0 || s.attract_s > 3600) abort();
    if (s.idle_export != 0 && s.idle_export != 1) abort();
    if (s.kiosk != 0 && s.kiosk != 1) abort();
    if (s.fps < 1 || s.fps > 60) abort();
    if (s.export_size < 64 || s.export_size > 2048) abort();
    check_rotation(s.pen_rotation);
    const float *a = s.pen_area;
    for (int i = 0; i < 4; i++)
        if (!isfinite(a[i])) abort();
    if (a[0] < 0 || a[1] < 0 || a[2] > 1 || a[3] > 1 || !(a[0] < a[2]) || !(a[1] < a[3])) abort();
    return 0;
}
