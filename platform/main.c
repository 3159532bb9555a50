/* main.c — the tracemove program: opens the display and the pens, restores
 * the session, and runs the one loop of design §3:
 *   poll → events → core → (tick) → render dirty rectangles → present.
 * The core is one static block (app.h); this file allocates nothing of its
 * own after start-up.
 *
 * Usage: tracemove [--fullscreen] [--size WxH] [--session FILE] [--kiosk]
 *                  [--replay FILE.evemu] [--exit-after MS] [--no-evdev]
 *                  [--pen-rotation 0|90|180|270] [--pen-area X0,Y0,X1,Y1]
 *                  [--config FILE] [--export DIR] */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ui/app.h"
#include "cli.h"
#include "evdev/input_evdev.h"
#include "platform.h"
#include "replay/input_replay.h"
#include "ui/settings.h"

#define DEFAULT_CONFIG "/etc/tracemove/tracemove.conf"

static tm_app_t app;
static volatile sig_atomic_t stop_requested;

static void on_signal(int sig) { (void)sig; stop_requested = 1; }

/* The hint database: the settings' "database", else the one installed
 * with the app, else default.tmdb beside the binary (build/ in a checkout). */
static const char *default_db(const char *configured, char *buf, size_t len)
{
    if (configured && *configured) return configured;
    if (access("/usr/share/tracemove/default.tmdb", R_OK) == 0) return "/usr/share/tracemove/default.tmdb";
    char exe[TM_PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return NULL;
    exe[n] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash) return NULL;
    *slash = 0;
    snprintf(buf, len, "%s/default.tmdb", exe);
    return access(buf, R_OK) == 0 ? buf : NULL;
}

static void usage(void)
{
    fprintf(stderr,
            "usage: tracemove [--fullscreen] [--size WxH] [--session FILE] [--kiosk]\n"
            "                 [--replay FILE.evemu] [--exit-after MS] [--no-evdev]\n"
            "                 [--pen-rotation 0|90|180|270] [--pen-area X0,Y0,X1,Y1]\n"
            "                 [--config FILE] [--export DIR] [--db FILE.tmdb]\n"
            "  --pen-area: the part of the screen the pen covers, as fractions (default 0,0,1,1)\n"
            "  --config: settings file (default " DEFAULT_CONFIG "; see board/tracemove.conf)\n"
            "  --export: the folder Save writes the GIF, PNG and SVG files to\n");
}

/* $TRACEMOVE_STATE_DIR, $STATE_DIRECTORY (systemd), $XDG_STATE_HOME/tracemove
 * or ~/.local/state/tracemove; created if missing. */
static void default_session_path(char *out, size_t len)
{
    const char *dir = getenv("TRACEMOVE_STATE_DIR");
    char buf[TM_PATH_MAX];
    if (!dir || !*dir) dir = getenv("STATE_DIRECTORY");
    if (!dir || !*dir) {
        const char *xdg = getenv("XDG_STATE_HOME"), *home = getenv("HOME");
        if (xdg && *xdg) snprintf(buf, sizeof buf, "%s/tracemove", xdg);
        else snprintf(buf, sizeof buf, "%s/.local/state/tracemove", home && *home ? home : "/tmp");
        dir = buf;
    }
    /* mkdir -p */
    char path[TM_PATH_MAX];
    snprintf(path, sizeof path, "%s", dir);
    for (char *p = path + 1; *p; p++)
        if (*p == '/') { *p = 0; mkdir(path, 0755); *p = '/'; }
    mkdir(path, 0755);
    snprintf(out, len, "%s/session.tmsn", path);
}

int main(int argc, char **argv)
{
    tm_display_config_t dc = { 1280, 800, 0, "TraceMove" };
    static char session[TM_PATH_MAX + 32];
    static tm_settings_t set;
    const char *replay_path = NULL, *config = NULL;
    int use_evdev = 1;
    long exit_after = -1;
    char err[1024], cfg_err[600];
    session[0] = 0;
    int cli = tm_cli_main(argc, argv);
    if (cli >= 0) return cli;
    /* the settings file first; options on the command line override it */
    for (int i = 1; i + 1 < argc; i++)
        if (!strcmp(argv[i], "--config")) config = argv[i + 1];
    tm_settings_defaults(&set);
    int cfg_problems = tm_settings_load(&set, config ? config : DEFAULT_CONFIG, config == NULL, cfg_err, sizeof cfg_err);
    if (cfg_problems) fprintf(stderr, "tracemove: %s\n", cfg_err);
    int pen_rotation = set.pen_rotation, kiosk = set.kiosk;
    float pen_area[4];
    memcpy(pen_area, set.pen_area, sizeof pen_area);
    if (set.session[0]) snprintf(session, sizeof session, "%s", set.session);
    const char *export_folder = set.export_folder[0] ? set.export_folder : NULL;
    static char db_buf[TM_PATH_MAX + 16];
    const char *db_path = default_db(set.database, db_buf, sizeof db_buf);
    if (kiosk) dc.fullscreen = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--fullscreen")) dc.fullscreen = 1;
        else if (!strcmp(a, "--config") && i + 1 < argc) i++;
        else if (!strcmp(a, "--export") && i + 1 < argc) export_folder = argv[++i];
        else if (!strcmp(a, "--db") && i + 1 < argc) db_path = argv[++i];
        else if (!strcmp(a, "--kiosk")) { kiosk = 1; dc.fullscreen = 1; }
        else if (!strcmp(a, "--no-evdev")) use_evdev = 0;
        else if (!strcmp(a, "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &dc.width, &dc.height) != 2) { usage(); return 2; }
        } else if (!strcmp(a, "--session") && i + 1 < argc) snprintf(session, sizeof session, "%s", argv[++i]);
        else if (!strcmp(a, "--replay") && i + 1 < argc) replay_path = argv[++i];
        else if (!strcmp(a, "--exit-after") && i + 1 < argc) exit_after = atol(argv[++i]);
        else if (!strcmp(a, "--pen-rotation") && i + 1 < argc) {
            pen_rotation = atoi(argv[++i]);
            if (pen_rotation % 90 || pen_rotation < 0 || pen_rotation > 270) { usage(); return 2; }
        } else if (!strcmp(a, "--pen-area") && i + 1 < argc) {
            if (sscanf(argv[++i], "%f,%f,%f,%f", &pen_area[0], &pen_area[1], &pen_area[2], &pen_area[3]) != 4 ||
                pen_area[0] >= pen_area[2] || pen_area[1] >= pen_area[3]) { usage(); return 2; }
        }
        else if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(); return 0; }
        else { fprintf(stderr, "tracemove: unknown option %s\n", a); usage(); return 2; }
    }
    if (!session[0]) default_session_path(session, sizeof session);

    tm_display_t *disp;
    if (tm_display_open(&disp, &dc, err, sizeof err) != 0) {
        fprintf(stderr, "tracemove: %s\n", err);
        return 1;
    }
    int w, h;
    tm_display_size(disp, &w, &h);
    tm_app_config_t ac = { .width = w, .height = h, .session_path = session, .kiosk = kiosk, .autosave = 1,
                           .export_folder = export_folder, .export_size = set.export_size,
                           .db_path = db_path,
                           .idle_ms = (uint32_t)set.idle_timeout_s * 1000u, .attract_ms = (uint32_t)set.attract_s * 1000u,
                           .idle_export = set.idle_export, .hint_live = set.live_hint };
    tm_app_init(&app, &ac, err, sizeof err);
    if (err[0]) fprintf(stderr, "tracemove: %s\n", err);
    if (cfg_problems) tm_app_say(&app, cfg_err);
    app.doc.fps = app.doc.fps ? app.doc.fps : set.fps;

    tm_evdev_t *pens = NULL;
    tm_evdev_config_t ec;
    memset(&ec, 0, sizeof ec);
    ec.dir = "/dev/input";
    tm_pen_map_default(&ec.map, w, h);
    ec.map.rotation = pen_rotation;
    memcpy(ec.map.area, pen_area, sizeof pen_area);
    if (use_evdev && tm_evdev_open(&pens, &ec) != 0) pens = NULL;
    tm_replay_t *rep = NULL;
    if (replay_path && tm_replay_open(&rep, replay_path, &ec.map, err, sizeof err) != 0) {
        fprintf(stderr, "tracemove: %s\n", err);
        tm_app_say(&app, err);
        rep = NULL;
    }
    fprintf(stderr, "tracemove: %s %dx%d, %d pen device(s), session %s, hints %s\n", tm_display_name(disp), w, h,
            pens ? tm_evdev_count(pens) : 0, session, app.db_ok ? db_path : "off");

    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    static tm_event_t evs[TM_MAX_EVENTS];
    static tm_rect_t rects[TM_MAX_DIRTY];
    uint32_t start = tm_clock_ms();
    while (!app.quit && !stop_requested) {
        uint32_t now = tm_clock_ms();
        int n = tm_display_poll(disp, evs, TM_MAX_EVENTS);
        for (int i = 0; i < n; i++) {
            tm_app_event(&app, &evs[i]);
            if (evs[i].type == TM_EV_RESIZE) {
                ec.map.screen_w = evs[i].size.width;
                ec.map.screen_h = evs[i].size.height;
                if (pens) tm_evdev_set_map(pens, &ec.map);
                if (rep) tm_replay_set_map(rep, &ec.map);
            }
        }
        if (pens) {
            n = tm_evdev_poll(pens, now, evs, TM_MAX_EVENTS);
            for (int i = 0; i < n; i++) tm_app_event(&app, &evs[i]);
        }
        if (rep) {
            n = tm_replay_poll(rep, now, evs, TM_MAX_EVENTS);
            for (int i = 0; i < n; i++) tm_app_event(&app, &evs[i]);
        }
        tm_app_tick(&app, now);
        int nr = tm_app_render(&app, rects, TM_MAX_DIRTY);
        if (nr) tm_display_present(disp, app.px.fb, app.layout.w, rects, nr);
        else tm_display_wait_frame(disp, 8);
        if (exit_after >= 0 && (long)(now - start) >= exit_after) break;
    }
    tm_app_shutdown(&app);
    if (rep) tm_replay_close(rep);
    if (pens) tm_evdev_close(pens);
    tm_display_close(disp);
    return 0;
}
