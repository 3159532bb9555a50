/* settings.c — see settings.h.  Reads the file with stdio into a fixed
 * 64 KiB buffer; lines longer than TM_SETTINGS_LINE_MAX bytes are refused. */
#include "settings.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void tm_settings_defaults(tm_settings_t *s)
{
    memset(s, 0, sizeof *s);
    s->idle_timeout_s = 120;
    s->attract_s = 30;
    s->idle_export = 1;
    s->fps = TM_DEFAULT_FPS;
    s->pen_area[2] = s->pen_area[3] = 1.0f;
    s->export_size = 600;
    s->shadow_strength = TM_STATIC_HINT_SHADOW_STRENGTH * 100 / 255;
    s->finger_drawing = 1;
}

static char *trim(char *a)
{
    while (*a == ' ' || *a == '\t') a++;
    char *e = a + strlen(a);
    while (e > a && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = 0;
    return a;
}

static int parse_int(const char *v, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    if (errno || end == v || *end || x < lo || x > hi) return -1;
    *out = (int)x;
    return 0;
}

static int parse_bool(const char *v, int *out)
{
    if (!strcmp(v, "yes") || !strcmp(v, "true") || !strcmp(v, "on") || !strcmp(v, "1")) { *out = 1; return 0; }
    if (!strcmp(v, "no") || !strcmp(v, "false") || !strcmp(v, "off") || !strcmp(v, "0")) { *out = 0; return 0; }
    return -1;
}

#define TM_STR_(x) #x
#define TM_STR(x) TM_STR_(x)

static int parse_rotation(const char *v, int *out)
{
    int r;
    if (parse_int(v, 0, 270, &r) || r % 90) return -1;
    *out = r;
    return 0;
}

/* Absolute paths only (the service has no useful working folder), shorter
 * than TM_PATH_MAX; returns NULL or what is wrong. */
static const char *parse_path(const char *v, char *out)
{
    size_t n = strlen(v);
    static char why[96];
    if (n >= TM_PATH_MAX) {
        snprintf(why, sizeof why, "is a path of %zu bytes, longer than the %d a path may have", n, TM_PATH_MAX - 1);
        return why;
    }
    if (n && v[0] != '/') return "needs an absolute path";
    memcpy(out, v, n + 1);
    return NULL;
}

/* One "key = value"; returns NULL or what is wrong. */
static const char *apply(tm_settings_t *s, const char *k, const char *v)
{
    if (!strcmp(k, "database")) return parse_path(v, s->database);
    if (!strcmp(k, "export_folder")) return parse_path(v, s->export_folder);
    if (!strcmp(k, "session")) return parse_path(v, s->session);
    if (!strcmp(k, "idle_timeout")) return parse_int(v, 10, 86400, &s->idle_timeout_s) ? "needs seconds from 10 to 86400" : NULL;
    if (!strcmp(k, "attract_time")) return parse_int(v, 0, 3600, &s->attract_s) ? "needs seconds from 0 to 3600" : NULL;
    if (!strcmp(k, "idle_export")) return parse_bool(v, &s->idle_export) ? "needs yes or no" : NULL;
    if (!strcmp(k, "fps")) return parse_int(v, 1, 60, &s->fps) ? "needs a frame rate from 1 to 60" : NULL;
    if (!strcmp(k, "pen_rotation")) return parse_rotation(v, &s->pen_rotation) ? "needs 0, 90, 180 or 270" : NULL;
    if (!strcmp(k, "screen_rotation"))
        return "is not a setting TraceMove has: turn the screen with the display's own settings "
               "and the pen with pen_rotation";
    if (!strcmp(k, "kiosk")) return parse_bool(v, &s->kiosk) ? "needs yes or no" : NULL;
    if (!strcmp(k, "live_hint")) return parse_bool(v, &s->live_hint) ? "needs yes or no" : NULL;
    if (!strcmp(k, "shadow_strength"))
        return parse_int(v, 10, 100, &s->shadow_strength) ? "needs a percentage from 10 to 100" : NULL;
    if (!strcmp(k, "finger_drawing")) return parse_bool(v, &s->finger_drawing) ? "needs yes or no" : NULL;
    if (!strcmp(k, "export_size")) return parse_int(v, 64, 2048, &s->export_size) ? "needs pixels from 64 to 2048" : NULL;
    if (!strcmp(k, "pen_area")) {
        float a[4];
        char extra;
        /* written so that NaN (which sscanf reads from "nan") fails every test */
        if (sscanf(v, "%f , %f , %f , %f %c", &a[0], &a[1], &a[2], &a[3], &extra) != 4 || !(a[0] >= 0) ||
            !(a[1] >= 0) || !(a[2] <= 1) || !(a[3] <= 1) || !(a[0] < a[2]) || !(a[1] < a[3]))
            return "needs x0,y0,x1,y1 as fractions of the screen, x0 < x1, y0 < y1";
        memcpy(s->pen_area, a, sizeof a);
        return NULL;
    }
    return "is not a setting TraceMove knows";
}

/* Appends one problem sentence to err (sentences separated by '\n'). */
static void report(char *err, size_t errlen, const char *name, int lineno, const char *l, const char *why)
{
    size_t used = strlen(err);
    if (used + 1 >= errlen) return;
    snprintf(err + used, errlen - used, "%s%s:%d: \"%.40s\" %s.", used ? "\n" : "", name, lineno, l, why);
}

int tm_settings_parse(tm_settings_t *s, const char *text, size_t len, const char *name,
                      char *err, size_t errlen)
{
    int problems = 0, lineno = 0;
    size_t i = 0;
    if (errlen) err[0] = 0;
    /* a UTF-8 byte-order mark (some editors write one) is not part of the first key */
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB && (unsigned char)text[2] == 0xBF)
        i = 3;
    while (i < len) {
        char line[TM_SETTINGS_LINE_MAX + 1];
        size_t n = 0;
        int too_long = 0, nul = 0;
        lineno++;
        while (i < len && text[i] != '\n') {
            if (text[i] == 0) nul = 1;
            else if (n + 1 < sizeof line) line[n++] = text[i];
            else too_long = 1;
            i++;
        }
        i++;
        line[n] = 0;
        char *l = trim(line);
        if (!nul && (!*l || *l == '#')) continue;
        const char *why = NULL;
        char *eq = strchr(l, '=');
        if (nul) why = "holds a NUL byte (is this a text file?)";
        else if (too_long) why = "is longer than " TM_STR(TM_SETTINGS_LINE_MAX) " characters and was not read";
        else if (!eq) why = "is not of the form key = value";
        else {
            *eq = 0;
            why = apply(s, trim(l), trim(eq + 1));
        }
        if (why) {
            if (errlen) report(err, errlen, name, lineno, trim(l), why);
            problems++;
        }
    }
    return problems;
}

int tm_settings_load(tm_settings_t *s, const char *path, int missing_ok, char *err, size_t errlen)
{
    static char text[64 * 1024];
    FILE *f = fopen(path, "r");
    if (errlen) err[0] = 0;
    if (!f) {
        if (errno == ENOENT && missing_ok) return 0;
        snprintf(err, errlen, "The settings file %s cannot be read: %s.", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        fclose(f);
        snprintf(err, errlen, "The settings file %s is a folder, not a file; it was not used.", path);
        return -1;
    }
    size_t n = fread(text, 1, sizeof text, f);
    int failed = ferror(f), e = errno;
    int big = !failed && n == sizeof text && fgetc(f) != EOF;
    fclose(f);
    if (failed) {
        snprintf(err, errlen, "The settings file %s cannot be read: %s.", path, strerror(e));
        return -1;
    }
    if (big) {
        snprintf(err, errlen, "The settings file %s is larger than 64 KiB; it was not used.", path);
        return -1;
    }
    return tm_settings_parse(s, text, n, path, err, errlen);
}
