/* app.c — the drawing station's entry points: tm_app_init, tm_app_event
 * (each input event to the pen, keys, resize), tm_app_tick (playback, the
 * export job, the database's checks and hint slices, the kiosk, messages,
 * autosave), and what every
 * part uses: messages in the bar, frame changes, stopping playback.
 * The rest of the station is split by job over app/ui/ (app_internal.h
 * lists the files).  One thread; nothing allocates after tm_app_init. */
#include "app_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The command that builds the default database, named when it is missing. */
#define APP_DB_BUILD_COMMAND "make db-default"

void tm_app_say(tm_app_t *app, const char *sentence)
{
    size_t n = strlen(sentence);
    if (n >= sizeof app->msg.text) n = sizeof app->msg.text - 1;
    memcpy(app->msg.text, sentence, n);
    app->msg.text[n] = 0;
    app->msg.until = 0;   /* the next tick starts its time */
    app_dirty_add(app, app->layout.message_bar);
}

void app_report(tm_app_t *app, tm_doc_status_t st)
{
    if (st != TM_DOC_OK && st != TM_DOC_NOTHING) tm_app_say(app, tm_doc_status_text(st));
}

void app_log(tm_app_t *app, const char *fmt, ...)
{
    if (!app->cfg.log) return;
    char line[TM_PATH_MAX + 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    app->cfg.log(app->cfg.log_ctx, line);
}

const char *app_status_text(const tm_app_t *app)
{
    if (app->play.playing && !app->kiosk.attract) return "Playing \xe2\x80\x94 tap Stop";
    if (app->msg.no_db[0] && !app->kiosk.attract) return app->msg.no_db;
    return NULL;
}

int app_doc_has_ink(const tm_app_t *app)
{
    for (uint32_t f = 0; f < app->doc.n_frames; f++)
        if (tm_doc_frame_at_c(&app->doc, f)->n) return 1;
    return app->doc.drawing;
}

/* The export folder is ".../tracemove-YYYYMMDD-HHMMSS[-n]": the visitor is
 * told the time part as their animation's number, which is also how the
 * operator finds the folder; the whole path goes to the log. */
void app_export_saved(tm_app_t *app, const char *folder, char *msg, size_t len)
{
    app->msg.saves++;
    app_log(app, "saved animation %u to %s", (unsigned)app->msg.saves, folder);
    const char *base = strrchr(folder, '/');
    base = base ? base + 1 : folder;
    const char *num = strchr(base, '-');
    num = num ? strchr(num + 1, '-') : NULL;
    if (num && num[1]) snprintf(msg, len, "Saved! Your animation is number %s.", num + 1);
    else snprintf(msg, len, "Saved! Your animation is number %u.", (unsigned)app->msg.saves);
}

void app_frame_changed(tm_app_t *app)
{
    memset(app->moving.guessed, 0, sizeof app->moving.guessed);   /* they belong to the frame left */
    app_canvas_invalidate(app);
    app_strip_invalidate(app);
    /* the shadow follows the frame while hints are shown, including back
     * onto a drawn frame after an empty one */
    if (!app->play.playing && app->hint.show) app_hint_request(app, NULL);
}

void app_play_stop(tm_app_t *app)
{
    if (!app->play.playing) return;
    app->play.playing = 0;
    app->doc.cur = app->play.return_frame;
    app_frame_changed(app);
}

void tm_app_event(tm_app_t *app, const tm_event_t *ev)
{
    if (ev->type == TM_EV_PEN_DOWN || ev->type == TM_EV_PEN_MOVE || ev->type == TM_EV_KEY) {
        app->kiosk.last_input_ms = app->now;
        app->px.input_frame = 1;
    }
    if (ev->type == TM_EV_PEN_UP) app->px.input_frame = 1;
    switch (ev->type) {
    case TM_EV_PEN_DOWN: app_pen_down(app, ev); break;
    case TM_EV_PEN_MOVE: app_pen_move(app, ev); break;
    case TM_EV_PEN_UP: app_pen_up(app, ev); app_ring_update(app, ev, 0); break;
    case TM_EV_HOVER: if (!app->pen.down) app_ring_update(app, ev, ev->tool == TM_DEVICE_TOOL_ERASER || app->pen.tool == TM_UI_TOOL_ERASER); break;
    case TM_EV_KEY: if (!app->pen.down) app_key_action(app, ev->key); break;
    case TM_EV_RESIZE: tm_app_resize(app, ev->size.width, ev->size.height); break;
    case TM_EV_QUIT: app->quit = 1; break;
    case TM_EV_DEVICE:
        /* the pens found at start-up are not news; a pen coming back is */
        if (!(ev->flags & TM_EVF_ADDED)) {
            app->pen.devices_lost++;
            tm_app_say(app, "The pen was disconnected; what you drew is kept.");
        } else if (app->pen.devices_lost > 0) {
            app->pen.devices_lost--;
            tm_app_say(app, "The pen is connected again.");
        }
        break;
    default: break;
    }
}

/* The hint database refused after start-up: hints off, the station runs
 * on, the screen says so in one sentence and the log has the details. */
static void db_refused(tm_app_t *app)
{
    app->db_ok = 0;
    app->db_checking = 0;
    app->hint.ready = app->hint.wanted = app->hint.show = app->hint.have = 0;
    tm_animate_init(&app->moving.anim, NULL);
    app_chooser_prepare(app);
    const char *path = app->cfg.db_path ? app->cfg.db_path : "";
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(app->msg.no_db, sizeof app->msg.no_db,
             "Hints are off: the hint database %.200s is damaged; rebuild it with \"%s\".", base,
             APP_DB_BUILD_COMMAND);
    app_log(app, "%s", tm_db_message(&app->db));
    tm_app_say(app, tm_db_message(&app->db));
    app_canvas_invalidate(app);
}

/* The static hint's engine, on a database whose static part is verified. */
static void db_hint_start(tm_app_t *app)
{
    tm_static_hint_params_t hp;
    tm_static_hint_params_default(&hp);
    if (app->cfg.shadow_strength > 0) hp.shadow_strength = (uint32_t)app->cfg.shadow_strength * 255u / 100u;
    app->hint.ready = tm_static_hint_init(&app->hint.engine, &app->db, &hp) == TM_STATIC_HINT_OK;
}

/* One idle slice of the start-up work left for after the first frame;
 * none while another slice of work is due this frame.  First the moving
 * hint's marking of the poses the sketch reading gets wrong
 * (tm_animate_mark_step; until a clip is marked the match searches it
 * unmarked), then the database's checks (they also read the file into the
 * page cache ahead of the queries), then the moving hint's fit of its
 * blend of predictors.  Once the static hint's part is
 * verified its engine starts, in a slice of its own (its init alone is a
 * slice's worth). */
static void db_check_work(tm_app_t *app)
{
    if (app->hint.wanted || app->moving.guess_pending || app->play.playing) return;
    if (app->moving.marking) {
        app->moving.marking = tm_animate_mark_step(&app->moving.anim, TM_ANIMATE_MARK_SLICE);
        return;
    }
    if (!app->db_checking) {
        /* last, the moving hint's blend of predictors (tm_animate_fit_step;
         * until a motion is fitted it predicts as the captures do) */
        if (app->moving.fitting) app->moving.fitting = tm_animate_fit_step(&app->moving.anim, TM_ANIMATE_MARK_SLICE);
        return;
    }
    app->db_slices++;
    if (tm_db_verified(&app->db, TM_DB_PART_STATIC)) {
        db_hint_start(app);
        app->db_checking = 0;
        return;
    }
    if (tm_db_verify_step(&app->db, TM_DB_VERIFY_SLICE_UNITS) != TM_DB_OK) db_refused(app);
}

void tm_app_tick(tm_app_t *app, uint32_t now_ms)
{
    app->now = now_ms;
    tm_doc_t *d = &app->doc;
    if (app->play.playing && (int32_t)(now_ms - app->play.next_ms) >= 0) {
        d->cur = (d->cur + 1) % d->n_frames;
        app->play.next_ms += 1000u / (uint32_t)d->fps;
        if ((int32_t)(now_ms - app->play.next_ms) > 1000) app->play.next_ms = now_ms;
        app_frame_changed(app);
    }
    app_export_check(app);
    /* the idle slices only in display frames without input: a tap's own
     * frame is spent on what the tap shows */
    if (!app->px.input_frame) {
        db_check_work(app);
        app_layers_prepare(app);
    }
    app->px.input_frame = 0;
    app_hint_work(app);
    app_guess_work(app);
    app_chooser_tick(app);
    if (!app->kiosk.last_input_ms) app->kiosk.last_input_ms = now_ms;
    app_kiosk_tick(app);
    if (app->msg.text[0] && app->msg.until == 0) app->msg.until = now_ms + 8000u;
    if (app->msg.text[0] && (int32_t)(now_ms - app->msg.until) >= 0) {
        app->msg.text[0] = 0;
        app_dirty_add(app, app->layout.message_bar);
    }
    if (d->changes != app->save.last_seen_changes) {
        app->save.last_seen_changes = d->changes;
        app->save.last_change_ms = now_ms;
    }
    if (app->cfg.autosave && d->changes != app->save.saved_changes && !d->drawing && !d->change_open &&
        now_ms - app->save.last_change_ms >= TM_AUTOSAVE_MS)
        app_save_now(app);
}

int tm_app_init(tm_app_t *app, const tm_app_config_t *cfg, char *err, size_t errlen)
{
    /* Cleared: every small part (configuration, document, text, session
     * scratch, layout, pen, playback, kiosk, export, saving, messages,
     * dirty state, the chooser and the guess's flags), so an init on used
     * storage starts as fresh as on new.  The large ones (the animation,
     * the hint engine, the guess's scratch, the pixels: tens of megabytes)
     * are set by their own init or on first use and stay untouched here,
     * so their pages are not made resident before they are needed. */
    memset(&app->cfg, 0, sizeof app->cfg);
    memset(&app->doc, 0, sizeof app->doc);
    memset(&app->text, 0, sizeof app->text);
    memset(&app->io, 0, sizeof app->io);
    memset(&app->layout, 0, sizeof app->layout);
    memset(&app->dirty, 0, sizeof app->dirty);
    memset(&app->pen, 0, sizeof app->pen);
    memset(&app->play, 0, sizeof app->play);
    memset(&app->kiosk, 0, sizeof app->kiosk);
    memset(&app->export, 0, sizeof app->export);
    memset(&app->save, 0, sizeof app->save);
    memset(&app->msg, 0, sizeof app->msg);
    memset(&app->moving.chooser, 0, sizeof app->moving.chooser);
    memset(app->moving.guessed, 0, sizeof app->moving.guessed);
    app->moving.guess_pending = 0;
    app->moving.rig_view = 0;
    app->quit = 0;
    app->cfg = *cfg;
    err[0] = 0;
    tm_doc_init(&app->doc);
    tm_doc_note_hook(&app->doc, app_skeleton_note_swap, app);   /* skeleton edits undo with the rest */
    app->pen.onion = TM_ONION_DEFAULT;
    app->pen.tool = TM_UI_TOOL_PEN;
    app->pen.devices_lost = 0;
    char terr[256];
    terr[0] = 0;
    int scale = (int)(20.0f * (cfg->height > 0 ? (float)cfg->height / 800.0f : 1.0f));
    if (scale < 12) scale = 12;
    if (scale > 30) scale = 30;
    if (tm_text_init(&app->text, cfg->font_path ? cfg->font_path : TM_FONT_PATH,
                     cfg->font_bold_path ? cfg->font_bold_path : TM_FONT_BOLD_PATH, scale, terr, sizeof terr) != 0)
        snprintf(err, errlen, "%s", terr);
    app->moving.drag_joint = -1;
    app->moving.fix_stroke = -1;
    app->db_ok = 0;
    app->msg.text[0] = 0;
    app->msg.until = 0;
    app->msg.no_db[0] = 0;
    app->msg.saves = 0;
    memset(&app->shown, 0, sizeof app->shown);
    app->db_checking = 0;
    app->db_slices = 0;
    if (cfg->db_path) {
        /* the header and section table at once, the moving hint's small part
         * before it is read here, the rest in idle slices (db_check_work) */
        tm_db_status_t de = tm_db_open_ex(&app->db, cfg->db_path, NULL,
                                          TM_DB_OPEN_LAZY | (cfg->cpu_crc32 ? TM_DB_OPEN_CRC_ARMV8 : 0u));
        if (de == TM_DB_OK) de = tm_db_verify(&app->db, TM_DB_PART_MOTION);
        app->db_ok = de == TM_DB_OK;
        app->db_checking = app->db_ok && !tm_db_verify_done(&app->db);
        if (!app->db_ok) {
            /* the station runs on without hints: the log has the details,
             * the screen one sentence */
            snprintf(err, errlen, "%s", tm_db_message(&app->db));
            if (app->db.map) {   /* refused after the open: nothing reads it */
                tm_db_status_t kept = app->db.err;
                tm_db_close(&app->db);
                snprintf(app->db.message, sizeof app->db.message, "%s", err);
                app->db.err = kept;
            }
            const char *base = strrchr(cfg->db_path, '/');
            base = base ? base + 1 : cfg->db_path;
            snprintf(app->msg.no_db, sizeof app->msg.no_db,
                     de == TM_DB_ERR_OPEN ? "Hints are off: the hint database %.200s is missing; build it with \"%s\"."
                                          : "Hints are off: the hint database %.200s is damaged or out of date; rebuild it with \"%s\".",
                     base, APP_DB_BUILD_COMMAND);
        }
    } else {
        snprintf(app->msg.no_db, sizeof app->msg.no_db,
                 "Hints are off: there is no hint database; build it with \"%s\".", APP_DB_BUILD_COMMAND);
    }
    tm_animate_init_deferred(&app->moving.anim, app->db_ok ? &app->db : NULL);
    app->moving.marking = app->moving.anim.set.n_clips > 0;
    app->moving.fitting = app->moving.marking;
    app_chooser_prepare(app);
    app->hint.ready = app->hint.wanted = app->hint.show = app->hint.have = 0;
    app->hint.frame = 0;
    app->hint.frame_version = 0;
    if (app->db_ok && tm_db_verified(&app->db, TM_DB_PART_STATIC)) db_hint_start(app);
    tm_app_resize(app, cfg->width, cfg->height);
    if (err[0]) app_log(app, "%s", err);
    if (terr[0]) tm_app_say(app, terr);
    if (cfg->session_path) {
        char lerr[400];
        tm_session_status_t st = tm_session_load(cfg->session_path, &app->doc, &tm_fs_posix, &app->io,
                                                 lerr, sizeof lerr);
        if (st != TM_SESSION_OK && st != TM_SESSION_MISSING) {
            char moved[TM_PATH_MAX + 16], msg[sizeof lerr + sizeof moved + 64];
            if (st != TM_SESSION_UNREADABLE &&
                tm_session_quarantine(cfg->session_path, &tm_fs_posix, moved, sizeof moved) == 0)
                snprintf(msg, sizeof msg, "%s It was kept as %s; starting a new animation.", lerr, moved);
            else
                snprintf(msg, sizeof msg, "%s Starting a new animation; the file was left where it is.", lerr);
            tm_app_say(app, msg);
            snprintf(err, errlen, "%s", msg);
            /* Do not overwrite a file we could not read with an empty one. */
            if (st == TM_SESSION_UNREADABLE) app->cfg.autosave = 0;
        }
    }
    app_skeletons_from_io(app);
    app->save.saved_changes = app->save.last_seen_changes = app->doc.changes;
    tm_app_invalidate(app);
    return 0;
}
