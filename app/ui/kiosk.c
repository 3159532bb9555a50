/* kiosk.c — the station unattended: after a visitor leaves (idle_ms
 * without a touch) their animation is exported and kept as an archive,
 * recent archives play in turn (the attract loop), and the next touch
 * starts a fresh drawing.  A three-second press on the title opens the
 * operator panel (drawn in compose.c).
 *
 * A visitor's drawing never reaches the next one: when the loop begins the
 * session is saved empty, and the archives it plays are never saved into
 * the session.  On the first tick the archives already in visitors/ are
 * found again (the newest eight, by name, which holds the time) and the
 * half-written exports a killed station left (.partial-tracemove-*) are
 * removed.  Folders are listed with getdents64 into a fixed buffer (no
 * allocation).  Uses mkdir, unlink, rmdir and the wall clock for archive
 * names. */
#include "app_internal.h"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#define KIOSK_ARCHIVES ((int)(sizeof ((tm_app_kiosk_t *)0)->archives / sizeof ((tm_app_kiosk_t *)0)->archives[0]))

static int doc_has_ink(const tm_doc_t *d)
{
    for (uint32_t f = 0; f < d->n_frames; f++)
        if (tm_doc_frame_at_c(d, f)->n) return 1;
    return 0;
}

static void archive_dir_of(const tm_app_t *app, char *out, size_t len)
{
    if (app->cfg.archive_dir) { snprintf(out, len, "%s", app->cfg.archive_dir); return; }
    const char *sp = app->cfg.session_path;
    const char *slash = sp ? strrchr(sp, '/') : NULL;
    if (slash) snprintf(out, len, "%.*s/visitors", (int)(slash - sp), sp);
    else snprintf(out, len, "visitors");
}

/* Keeps the visitor's animation: exported (when configured) and saved as
 * an archive next to the session, never deleted by the station. */
static void visitor_keep(tm_app_t *app)
{
    if (app->cfg.idle_export && app->cfg.export_folder && !app->export.running) app_export_begin(app);
    if (!app->cfg.session_path) return;
    char dir[TM_PATH_MAX], path[TM_PATH_MAX + 64], err[400], stamp[32];
    archive_dir_of(app, dir, sizeof dir);
    mkdir(dir, 0750);
    time_t t = time(NULL);
    struct tm tmv;
    gmtime_r(&t, &tmv);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tmv);
    snprintf(path, sizeof path, "%s/visitor-%s-%u.tmsn", dir, stamp, (unsigned)app->now);
    app_skeletons_to_io(app);
    if (tm_session_save(path, &app->doc, &tm_fs_posix, &app->io, err, sizeof err) != TM_SESSION_OK) {
        tm_app_say(app, err);
        return;
    }
    app->kiosk.archive_head = (app->kiosk.archive_head + 1) % KIOSK_ARCHIVES;
    snprintf(app->kiosk.archives[app->kiosk.archive_head], sizeof app->kiosk.archives[0], "%s", path);
    if (app->kiosk.n_archives < KIOSK_ARCHIVES) app->kiosk.n_archives++;
}

/* Calls fn for every entry of folder dir (not . and ..); 0, or -1 when dir
 * cannot be opened. */
static int dir_each(const char *dir, void (*fn)(void *ctx, const char *dir, const char *name), void *ctx)
{
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return -1;
    _Alignas(8) char buf[4096];
    for (;;) {
        long n = syscall(SYS_getdents64, fd, buf, sizeof buf);
        if (n <= 0) break;
        for (long off = 0; off < n;) {
            const struct { uint64_t ino; int64_t off; unsigned short reclen; unsigned char type; char name[]; } *d =
                (const void *)(buf + off);
            if (strcmp(d->name, ".") && strcmp(d->name, "..")) fn(ctx, dir, d->name);
            off += d->reclen;
        }
    }
    close(fd);
    return 0;
}

static void unlink_in(void *ctx, const char *dir, const char *name)
{
    (void)ctx;
    char p[TM_PATH_MAX + 300];
    if (snprintf(p, sizeof p, "%s/%s", dir, name) < (int)sizeof p) unlink(p);
}

/* A half-written export of a station killed while saving: its files, then it. */
static void partial_remove(void *ctx, const char *dir, const char *name)
{
    (void)ctx;
    static const char prefix[] = ".partial-tracemove-";
    if (strncmp(name, prefix, sizeof prefix - 1) != 0) return;
    char p[TM_PATH_MAX + 300];
    if (snprintf(p, sizeof p, "%s/%s", dir, name) >= (int)sizeof p) return;
    dir_each(p, unlink_in, NULL);
    rmdir(p);
}

/* The newest KIOSK_ARCHIVES visitor-*.tmsn names, newest first. */
typedef struct { char name[KIOSK_ARCHIVES][128]; int n; } newest_t;

static void archive_seen(void *ctx, const char *dir, const char *name)
{
    (void)dir;
    newest_t *nw = ctx;
    size_t len = strlen(name);
    if (strncmp(name, "visitor-", 8) != 0 || len < 13 || len >= sizeof nw->name[0] ||
        strcmp(name + len - 5, ".tmsn") != 0)
        return;
    int at = nw->n;
    while (at > 0 && strcmp(name, nw->name[at - 1]) > 0) at--;
    if (at >= KIOSK_ARCHIVES) return;
    int last = nw->n < KIOSK_ARCHIVES ? nw->n : KIOSK_ARCHIVES - 1;
    memmove(nw->name[at + 1], nw->name[at], (size_t)(last - at) * sizeof nw->name[0]);
    snprintf(nw->name[at], sizeof nw->name[0], "%s", name);
    if (nw->n < KIOSK_ARCHIVES) nw->n++;
}

/* After a restart: the archives in visitors/ play again, and no half-written
 * export stays in the export folder. */
static void kiosk_start(tm_app_t *app)
{
    app->kiosk.started = 1;
    if (app->cfg.export_folder) dir_each(app->cfg.export_folder, partial_remove, NULL);
    if (!app->cfg.session_path || app->kiosk.n_archives) return;
    char dir[TM_PATH_MAX];
    archive_dir_of(app, dir, sizeof dir);
    static newest_t nw;
    nw.n = 0;
    if (dir_each(dir, archive_seen, &nw) != 0 || nw.n == 0) return;
    /* the ring: archive_head is the newest, the older ones before it */
    for (int k = 0; k < nw.n; k++)
        snprintf(app->kiosk.archives[nw.n - 1 - k], sizeof app->kiosk.archives[0], "%s/%s", dir, nw.name[k]);
    app->kiosk.n_archives = nw.n;
    app->kiosk.archive_head = nw.n - 1;
}

static void attract_show(tm_app_t *app)
{
    tm_doc_clear(&app->doc);
    tm_animate_forget(&app->moving.anim);
    if (app->kiosk.n_archives) {
        int k = (app->kiosk.archive_head - app->kiosk.attract_pick % app->kiosk.n_archives + KIOSK_ARCHIVES) % KIOSK_ARCHIVES;
        char err[400];
        if (tm_session_load(app->kiosk.archives[k], &app->doc, &tm_fs_posix, &app->io, err, sizeof err) != TM_SESSION_OK)
            tm_doc_clear(&app->doc);
    }
    /* what plays is an archive, not the session: autosave leaves it alone */
    app->save.saved_changes = app->save.last_seen_changes = app->doc.changes;
    app->play.playing = tm_doc_frame_count(&app->doc) > 1;
    app->doc.cur = 0;
    app->play.return_frame = 0;
    app->play.next_ms = app->now + 1000u / (uint32_t)app->doc.fps;
    app->kiosk.attract_until = app->now + app->cfg.attract_ms;
    tm_app_say(app, "Touch the screen with the pen to start drawing your own animation!");
    app->msg.until = app->now + app->cfg.attract_ms + 1;
    tm_app_invalidate(app);
}

static void attract_begin(tm_app_t *app)
{
    tm_stroke_id_t id;
    if (app->doc.drawing) tm_doc_draw_end(&app->doc, &id);
    if (app->doc.change_open) tm_doc_change_end(&app->doc);
    if (doc_has_ink(&app->doc)) visitor_keep(app);
    /* the session belongs to the next visitor: saved empty, so a
     * station killed during the loop starts blank */
    tm_doc_clear(&app->doc);
    tm_doc_forget_history(&app->doc);
    tm_animate_forget(&app->moving.anim);
    if (app->cfg.fps) app->doc.fps = app->cfg.fps;
    app->doc.changes++;
    app_save_now(app);
    app->kiosk.attract = 1;
    app->kiosk.attract_pick = 0;
    app->pen.mode = TM_MODE_DRAW;
    app->moving.rig_view = 0;
    app->hint.show = app->hint.have = 0;
    attract_show(app);
}

/* The next visitor: a fresh, empty animation (the last one is kept). */
void app_attract_end(tm_app_t *app)
{
    app->kiosk.attract = 0;
    app->play.playing = 0;
    tm_doc_clear(&app->doc);
    tm_doc_forget_history(&app->doc);
    if (app->cfg.fps) app->doc.fps = app->cfg.fps;
    tm_animate_forget(&app->moving.anim);
    if (app->hint.ready) tm_static_hint_reset(&app->hint.engine);
    app->pen.tool = TM_UI_TOOL_PEN;
    tm_app_say(app, "Welcome! Draw a character with the pen; the buttons help you animate it.");
    tm_app_invalidate(app);
}

/* The title, where the operator's hold shows its progress. */
tm_rect_t app_title_rect(const tm_app_t *app)
{
    return (tm_rect_t){ (int)(12 * app->layout.ui), 0, (int)(180 * app->layout.ui), app->layout.title.h };
}

/* How far the operator's hold on the title has come, 0..1 (0: none). */
float app_operator_hold(const tm_app_t *app)
{
    if (!app->pen.down || app->pen.press != TM_PRESS_TITLE || app->kiosk.operator_panel) return 0.0f;
    float f = (float)(app->now - app->kiosk.title_down_ms) / (float)TM_OPERATOR_HOLD_MS;
    return f < 0.0f ? 0.0f : f > 1.0f ? 1.0f : f;
}

/* While the title is held its progress bar grows; at TM_OPERATOR_HOLD_MS
 * the panel opens, before the pen lifts. */
static void operator_hold_tick(tm_app_t *app)
{
    if (!app->pen.down || app->pen.press != TM_PRESS_TITLE || app->kiosk.operator_panel) return;
    app_dirty_add(app, app_title_rect(app));
    if (app->now - app->kiosk.title_down_ms >= TM_OPERATOR_HOLD_MS) {
        app->kiosk.operator_panel = 1;
        app_screen_invalidate(app);
    }
}

void app_kiosk_tick(tm_app_t *app)
{
    operator_hold_tick(app);
    if (!app->kiosk.started) kiosk_start(app);
    app_skeleton_watch(app);
    if (!app->cfg.kiosk || !app->cfg.idle_ms) return;
    if (app->kiosk.attract) {
        if ((int32_t)(app->now - app->kiosk.attract_until) >= 0 && app->kiosk.n_archives > 1) {
            app->kiosk.attract_pick++;
            attract_show(app);
        }
        return;
    }
    if (app->pen.down || app->kiosk.operator_panel) return;
    if (app->now - app->kiosk.last_input_ms >= app->cfg.idle_ms) attract_begin(app);
}

/* The operator panel's i-th button (0 Close, 1 Save now, 2 Next visitor,
 * 3 Quit), centred on the screen.  The panel opens on a three-second press
 * on the title. */
tm_rect_t app_operator_rect(const tm_app_t *app, int i)
{
    int w = (int)(260 * app->layout.ui), h = (int)(64 * app->layout.ui), gap = (int)(12 * app->layout.ui);
    int x = (app->layout.w - w) / 2, y0 = app->layout.h / 2 - 2 * (h + gap);
    return (tm_rect_t){ x, y0 + i * (h + gap), w, h };
}

/* Returns 1 when the press belonged to the operator panel. */
int app_operator_press(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->kiosk.operator_panel) return 0;
    for (int i = 0; i < 4; i++) {
        if (!tm_rect_contains(app_operator_rect(app, i), (int)ev->x, (int)ev->y)) continue;
        if (i == 1) {
            /* "Save now": the session, and the export when there is a folder */
            app_save_now(app);
            if (app->cfg.export_folder && !app->export.running) app_export_begin(app);
        }
        if (i == 2) { app->kiosk.operator_panel = 0; attract_begin(app); app_attract_end(app); }
        if (i == 3) app->quit = 1;
        break;
    }
    app->kiosk.operator_panel = 0;
    app_screen_invalidate(app);
    return 1;
}
