/* settings.h — the station's one configuration file (board/tracemove.conf
 * documents every key).  Plain "key = value" lines, '#' comments, a UTF-8
 * byte-order mark allowed; unknown keys, bad values, NUL bytes and lines
 * too long are refused each with one sentence naming the file and the line,
 * and the station then runs on its defaults for that key.
 *
 * Precedence: the command line over the settings file over the defaults
 * (tm_settings_defaults); platform/main.c applies them in that order. */
#ifndef TM_SETTINGS_H
#define TM_SETTINGS_H

#include <stddef.h>
#include "tm_config.h"

/* The longest line read: a key, " = " and a path of TM_PATH_MAX − 1 bytes. */
#define TM_SETTINGS_LINE_MAX 575

typedef struct {
    char database[TM_PATH_MAX];      /* hint database ("" = build/default.tmdb or none) */
    char export_folder[TM_PATH_MAX]; /* where Save writes ("" = Save is off)          */
    char session[TM_PATH_MAX];       /* session file ("" = the state folder's)        */
    int idle_timeout_s;              /* kiosk: idle seconds before the attract loop   */
    int attract_s;                   /* kiosk: how long the attract loop plays        */
    int idle_export;                 /* kiosk: export the visitor's work on timeout   */
    int fps;                         /* project frame rate                            */
    int pen_rotation;                /* 0, 90, 180, 270                               */
    float pen_area[4];               /* screen fractions the pen covers               */
    int kiosk;                       /* full screen, no quitting, idle loop           */
    int export_size;                 /* pixels of exported frames                     */
    int live_hint;                   /* the static hint follows every stroke          */
    int shadow_strength;             /* the shadow's strongest lines, percent of the
                                        hint engine's full level (10..100)           */
    int finger_drawing;              /* touches draw (no: they press buttons only)    */
} tm_settings_t;

void tm_settings_defaults(tm_settings_t *s);
/* Reads path over the current values.  Returns the number of problems
 * (0 = all good; -1 = the file could not be read, or is a folder); err
 * holds one sentence per problem, separated by '\n', as many as fit.  A
 * missing file with missing_ok is not a problem. */
int tm_settings_load(tm_settings_t *s, const char *path, int missing_ok, char *err, size_t errlen);
/* Parses text (for tests and fuzzing); name is used in messages. */
int tm_settings_parse(tm_settings_t *s, const char *text, size_t len, const char *name,
                      char *err, size_t errlen);

#endif
