/* main.c — the tracemove program: opens the display and the pens, restores
 * the session, and runs the one loop of design §3:
 *   poll → events → core → (tick) → render dirty rectangles → present.
 * The core is one static block (app.h); this file allocates nothing of its
 * own after start-up.
 *
 * Usage: tracemove [--fullscreen] [--size WxH] [--session FILE] [--kiosk|--no-kiosk]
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
#include "cpu/cpu_features.h"
#include "evdev/input_evdev.h"
#include "platform.h"
#include "replay/input_replay.h"
#include "ui/settings.h"

#define DEFAULT_CONFIG "/etc/tracemove/tracemove.conf"

static tm_app_t app;
static volatile sig_atomic_t stop_requested;

static void on_signal(int sig) { (void)sig; stop_requested = 1; }

/* The core's operator log: one line each on stderr (the journal on the
 * board). */
static void log_line(void *ctx, const char *line) { (void)ctx; fprintf(stderr, "tracemove: %s\n", line); }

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

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tracemove [--fullscreen] [--size WxH] [--session FILE] [--kiosk|--no-kiosk]\n"
            "                 [--replay FILE.evemu] [--exit-after MS] [--no-evdev]\n"
            "                 [--pen-rotation 0|90|180|270] [--pen-area X0,Y0,X1,Y1]\n"
            "                 [--config FILE] [--export DIR] [--db FILE.tmdb]\n"
            "  --pen-area: the part of the screen the pen covers, as fractions (default 0,0,1,1)\n"
            "  --config: settings file (default " DEFAULT_CONFIG "; see board/tracemove.conf);\n"
            "            an option on the command line wins over the file, the file over the defaults\n"
            "  --export: the folder Save writes the GIF, PNG and SVG files to\n");
    tm_cli_print_commands(out);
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

/* What the settings file and the command line ask for. */
typedef struct {
    tm_display_config_t dc;
    tm_settings_t set;
    char session[TM_PATH_MAX + 32];
    char db_buf[TM_PATH_MAX + 16];
    const char *replay_path, *export_folder, *db_path;
    int use_evdev, kiosk, pen_rotation;
    long exit_after;
    float pen_area[4];
    int cfg_problems;
    char cfg_err[4096];
} options_t;

/* The settings file first (--config, else DEFAULT_CONFIG); options on the
 * command line override it.  Returns -1 to go on, else the exit status. */
static int options_parse(options_t *o, int argc, char **argv)
{
    const char *config = NULL;
    o->dc = (tm_display_config_t){ 1280, 800, 0, "TraceMove" };
    o->use_evdev = 1;
    o->exit_after = -1;
    o->session[0] = 0;
    for (int i = 1; i + 1 < argc; i++)
        if (!strcmp(argv[i], "--config")) config = argv[i + 1];
    tm_settings_defaults(&o->set);
    o->cfg_problems = tm_settings_load(&o->set, config ? config : DEFAULT_CONFIG, config == NULL, o->cfg_err,
                                       sizeof o->cfg_err);
    /* every problem on its own line */
    for (const char *l = o->cfg_err; o->cfg_problems && *l;) {
        const char *nl = strchr(l, '\n');
        int len = nl ? (int)(nl - l) : (int)strlen(l);
        fprintf(stderr, "tracemove: %.*s\n", len, l);
        l += len + (nl != NULL);
    }
    o->pen_rotation = o->set.pen_rotation;
    o->kiosk = o->set.kiosk;
    memcpy(o->pen_area, o->set.pen_area, sizeof o->pen_area);
    if (o->set.session[0]) snprintf(o->session, sizeof o->session, "%s", o->set.session);
    o->export_folder = o->set.export_folder[0] ? o->set.export_folder : NULL;
    o->db_path = default_db(o->set.database, o->db_buf, sizeof o->db_buf);
    if (o->kiosk) o->dc.fullscreen = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--fullscreen")) o->dc.fullscreen = 1;
        else if (!strcmp(a, "--config") && i + 1 < argc) i++;
        else if (!strcmp(a, "--export") && i + 1 < argc) o->export_folder = argv[++i];
        else if (!strcmp(a, "--db") && i + 1 < argc) o->db_path = argv[++i];
        else if (!strcmp(a, "--kiosk")) { o->kiosk = 1; o->dc.fullscreen = 1; }
        else if (!strcmp(a, "--no-kiosk")) o->kiosk = 0;
        else if (!strcmp(a, "--no-evdev")) o->use_evdev = 0;
        else if (!strcmp(a, "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &o->dc.width, &o->dc.height) != 2) { usage(stderr); return 2; }
        } else if (!strcmp(a, "--session") && i + 1 < argc) snprintf(o->session, sizeof o->session, "%s", argv[++i]);
        else if (!strcmp(a, "--replay") && i + 1 < argc) o->replay_path = argv[++i];
        else if (!strcmp(a, "--exit-after") && i + 1 < argc) o->exit_after = atol(argv[++i]);
        else if (!strcmp(a, "--pen-rotation") && i + 1 < argc) {
            o->pen_rotation = atoi(argv[++i]);
            if (o->pen_rotation % 90 || o->pen_rotation < 0 || o->pen_rotation > 270) { usage(stderr); return 2; }
        } else if (!strcmp(a, "--pen-area") && i + 1 < argc) {
            float *pa = o->pen_area;
            if (sscanf(argv[++i], "%f,%f,%f,%f", &pa[0], &pa[1], &pa[2], &pa[3]) != 4 ||
                pa[0] >= pa[2] || pa[1] >= pa[3]) { usage(stderr); return 2; }
        }
        else if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else { fprintf(stderr, "tracemove: unknown option %s\n", a); usage(stderr); return 2; }
    }
    if (!o->session[0]) default_session_path(o->session, sizeof o->session);
    return -1;
}

/* The core on a w × h framebuffer, configured from the options. */
static void app_start(const options_t *o, int w, int h, char *err, size_t errlen)
{
    tm_app_config_t ac = { .width = w, .height = h, .session_path = o->session, .kiosk = o->kiosk, .autosave = 1,
                           .export_folder = o->export_folder, .export_size = o->set.export_size,
                           .db_path = o->db_path,
                           .idle_ms = (uint32_t)o->set.idle_timeout_s * 1000u,
                           .attract_ms = (uint32_t)o->set.attract_s * 1000u,
                           .idle_export = o->set.idle_export, .hint_live = o->set.live_hint,
                           .no_finger_drawing = !o->set.finger_drawing, .log = log_line,
                           .fps = o->set.fps, .shadow_strength = o->set.shadow_strength,
                           .cpu_crc32 = tm_cpu_has_crc32() };
    tm_app_init(&app, &ac, err, errlen);
    /* every start-up problem is told, on stderr and together in the message
     * bar: a refused database, a refused session (err holds the last of
     * the two), the settings' bad lines */
    static char said[sizeof o->cfg_err + 2048];
    said[0] = 0;
    int db_lost = o->db_path && !app.db_ok && tm_db_message(&app.db)[0] && strcmp(err, tm_db_message(&app.db)) != 0;
    if (db_lost) {
        fprintf(stderr, "tracemove: %s\n", tm_db_message(&app.db));
        snprintf(said, sizeof said, "%s", tm_db_message(&app.db));
    }
    if (err[0]) {
        fprintf(stderr, "tracemove: %s\n", err);
        size_t k = strlen(said);
        snprintf(said + k, sizeof said - k, "%s%s", k ? " " : "", err);
    }
    if (o->cfg_problems) {
        size_t k = strlen(said);
        snprintf(said + k, sizeof said - k, "%s%s", k ? " " : "", o->cfg_err);
    }
    for (char *c = said; *c; c++) if (*c == '\n') *c = ' ';
    if (said[0]) tm_app_say(&app, said);
    /* the settings' frame rate is the new animation's; a restored one keeps its own */
    if (tm_doc_frame_count(&app.doc) == 1 && tm_doc_frame_at(&app.doc, 0)->n == 0) app.doc.fps = o->set.fps;
}

/* The inputs: the pens under /dev/input (unless --no-evdev) and a replayed
 * recording (--replay), both mapped onto the w × h screen through ec->map. */
static void inputs_open(const options_t *o, int w, int h, tm_evdev_config_t *ec, tm_evdev_t **pens,
                        tm_replay_t **rep)
{
    char err[1024];
    memset(ec, 0, sizeof *ec);
    ec->dir = "/dev/input";
    tm_pen_map_default(&ec->map, w, h);
    ec->map.rotation = o->pen_rotation;
    memcpy(ec->map.area, o->pen_area, sizeof o->pen_area);
    *pens = NULL;
    if (o->use_evdev && tm_evdev_open(pens, ec) != 0) *pens = NULL;
    *rep = NULL;
    if (o->replay_path && tm_replay_open(rep, o->replay_path, &ec->map, err, sizeof err) != 0) {
        fprintf(stderr, "tracemove: %s\n", err);
        tm_app_say(&app, err);
        *rep = NULL;
    }
}

/* The loop of design §3, until the core quits, a signal arrives or
 * exit_after milliseconds have passed (exit_after < 0: never). */
static void run(tm_display_t *disp, tm_evdev_config_t *ec, tm_evdev_t *pens, tm_replay_t *rep, long exit_after)
{
    static tm_event_t evs[TM_MAX_EVENTS];
    static tm_rect_t rects[TM_MAX_DIRTY];
    uint32_t start = tm_clock_ms();
    while (!app.quit && !stop_requested) {
        uint32_t now = tm_clock_ms();
        int n = tm_display_poll(disp, evs, TM_MAX_EVENTS);
        for (int i = 0; i < n; i++) {
            tm_app_event(&app, &evs[i]);
            if (evs[i].type == TM_EV_RESIZE) {
                ec->map.screen_w = evs[i].size.width;
                ec->map.screen_h = evs[i].size.height;
                if (pens) tm_evdev_set_map(pens, &ec->map);
                if (rep) tm_replay_set_map(rep, &ec->map);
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
}

int main(int argc, char **argv)
{
    static options_t o;
    char err[1024];
    int cli = tm_cli_main(argc, argv);
    if (cli >= 0) return cli;
    int status = options_parse(&o, argc, argv);
    if (status >= 0) return status;

    tm_display_t *disp;
    if (tm_display_open(&disp, &o.dc, err, sizeof err) != 0) {
        fprintf(stderr, "tracemove: %s\n", err);
        return 1;
    }
    int w, h;
    tm_display_size(disp, &w, &h);
    app_start(&o, w, h, err, sizeof err);
    tm_evdev_t *pens;
    tm_replay_t *rep;
    tm_evdev_config_t ec;
    inputs_open(&o, w, h, &ec, &pens, &rep);
    fprintf(stderr, "tracemove: %s %dx%d, %d pen device(s), session %s, hints %s\n", tm_display_name(disp), w, h,
            pens ? tm_evdev_count(pens) : 0, o.session, app.db_ok ? o.db_path : "off");

    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    run(disp, &ec, pens, rep, o.exit_after);
    tm_app_shutdown(&app);
    if (rep) tm_replay_close(rep);
    if (pens) tm_evdev_close(pens);
    tm_display_close(disp);
    return 0;
}
