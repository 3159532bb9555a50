/* layout.c — where everything goes on screen, scaled to the framebuffer
 * (1.0 at 800 px tall, never below 0.6; buttons stay at least 48 px tall
 * where the screen has room), and the buttons: their labels, their
 * enabled, toggled and busy states from the station's state, what a tap
 * on each does, why a disabled one is disabled (said when it is tapped),
 * and the keyboard shortcuts that stand for them. */
#include "app_internal.h"

#include <stdio.h>
#include <string.h>

static const char *const button_labels[TM_BTN_COUNT] = {
    [TM_BTN_PEN] = "Pen", [TM_BTN_ERASER] = "Eraser", [TM_BTN_UNDO] = "Undo",
    [TM_BTN_REDO] = "Redo", [TM_BTN_ONION] = "Onion skin", [TM_BTN_PLAY] = "\xe2\x96\xb6 Play",
    [TM_BTN_SAVE] = "Save",
    [TM_BTN_ADD] = "+ New", [TM_BTN_DUP] = "Copy", [TM_BTN_DEL] = "Delete",
    [TM_BTN_PREV] = "\xe2\x97\x80", [TM_BTN_NEXT] = "\xe2\x96\xb6",
    [TM_BTN_SKELETON] = "Skeleton", [TM_BTN_GUESS] = "Guess skeleton", [TM_BTN_MOTION] = "Motion",
    [TM_BTN_TRAVEL] = "In place", [TM_BTN_RIG] = "Rig", [TM_BTN_FIXRIG] = "Fix rig",
    [TM_BTN_NEXTPOSE] = "Next frame", [TM_BTN_FILL] = "Fill",
    [TM_BTN_HINT] = "Hint", [TM_BTN_SHOWHINT] = "Show hint",
};

static void layout_compute(tm_app_t *app)
{
    int W = app->layout.w, H = app->layout.h;
    float u = (float)H / 800.0f;
    if ((float)W / 1280.0f < u) u = (float)W / 1280.0f;
    if (u < 0.6f) u = 0.6f;
    app->layout.ui = u;
    int m = (int)(12 * u), col = (int)(180 * u), bh = (int)(70 * u), gap = (int)(10 * u);
    int title_h = (int)(64 * u);   /* two lines of the 22 px prompt font */
    int strip_h = TM_THUMB_SIZE + (int)(40 * u);
    app->layout.title = (tm_rect_t){ 0, 0, W, title_h };
    app->layout.message_bar = (tm_rect_t){ col + 2 * m, 0, W - col - 3 * m, title_h };
    int side_w = W - col - (int)(2 * 180 * u) - 5 * m;   /* room for a two-column right panel */
    int side_h = H - title_h - strip_h - 2 * m;
    int side = side_w < side_h ? side_w : side_h;
    if (side > TM_MAX_SCREEN_H) side = TM_MAX_SCREEN_H;
    if (side < 64) side = 64;
    app->layout.canvas = (tm_rect_t){ col + 2 * m + (side_w - side) / 4, title_h + (side_h - side) / 2, side, side };
    app->layout.strip = (tm_rect_t){ m, H - strip_h - m / 2, W - 2 * m, strip_h };
    float scale = (float)side / TM_DOC_SIZE;
    app->layout.to_screen = (tm_xform_t){ scale, (float)app->layout.canvas.x, (float)app->layout.canvas.y };
    app->layout.to_cache = (tm_xform_t){ scale, 0, 0 };

    const int left[] = { TM_BTN_PEN, TM_BTN_ERASER, TM_BTN_UNDO, TM_BTN_REDO, TM_BTN_ONION, TM_BTN_PLAY,
                         TM_BTN_SAVE };
    int y0 = title_h + m;
    int fit = (app->layout.strip.y - y0) / 7 - gap;   /* seven buttons above the strip */
    if (bh < 48) bh = fit < 48 ? (fit > bh ? fit : bh) : 48;
    for (unsigned i = 0; i < sizeof left / sizeof left[0]; i++)
        app->layout.buttons[left[i]].r = (tm_rect_t){ m, y0 + (int)i * (bh + gap), col, bh };
    /* the frame strip: label, frame buttons, thumbnails */
    int sb = TM_THUMB_SIZE, sy = app->layout.strip.y + (app->layout.strip.h - sb) / 2, x = app->layout.strip.x;
    app->layout.strip_label = (tm_rect_t){ x, app->layout.strip.y, (int)(170 * u), app->layout.strip.h };
    x += app->layout.strip_label.w + gap;
    const int frame_btn[] = { TM_BTN_PREV, TM_BTN_NEXT, TM_BTN_ADD, TM_BTN_DUP, TM_BTN_DEL };
    const int frame_w[] = { 64, 64, 92, 92, 100 };
    for (unsigned i = 0; i < 5; i++) {
        int bw = (int)((float)frame_w[i] * u);
        app->layout.buttons[frame_btn[i]].r = (tm_rect_t){ x, sy, bw, sb };
        x += bw + gap;
    }
    app->layout.strip_thumbs_x = x + gap;
    /* the right panel: the moving hint's buttons in two columns, then the
     * small figure that names the joint to tap */
    int px0 = app->layout.canvas.x + app->layout.canvas.w + 2 * m, pw = W - m - px0;
    int cw = (pw - gap) / 2, rh = (int)(58 * u);
    int rfit = (app->layout.strip.y - y0) / 6 - gap;  /* five rows and the figure */
    if (rh < 48) rh = rfit < 48 ? (rfit > rh ? rfit : rh) : 48;
    const int panel[][2] = { { TM_BTN_HINT, TM_BTN_SHOWHINT },
                             { TM_BTN_SKELETON, TM_BTN_GUESS }, { TM_BTN_MOTION, TM_BTN_TRAVEL },
                             { TM_BTN_RIG, TM_BTN_FIXRIG }, { TM_BTN_NEXTPOSE, TM_BTN_FILL } };
    int py = y0;
    for (unsigned i = 0; i < 5; i++, py += rh + gap)
        for (int j = 0; j < 2; j++)
            app->layout.buttons[panel[i][j]].r = (tm_rect_t){ px0 + j * (cw + gap), py, cw, rh };
    int fb = app->layout.strip.y - gap - py;
    app->layout.figure_box = (tm_rect_t){ px0, py, pw, fb > 0 ? fb : 0 };
    /* the last hint, small, in the same place when not marking */
    int hs = fb < pw ? fb : pw;
    app->layout.hint_box = (tm_rect_t){ px0 + (pw - hs) / 2, py, hs > 0 ? hs : 0, hs > 0 ? hs : 0 };
    for (int i = 0; i < TM_BTN_COUNT; i++) app->layout.buttons[i].label = button_labels[i];
}

void tm_app_resize(tm_app_t *app, int w, int h)
{
    if (w > TM_MAX_SCREEN_W) w = TM_MAX_SCREEN_W;
    if (h > TM_MAX_SCREEN_H) h = TM_MAX_SCREEN_H;
    if (w < 320) w = 320;
    if (h < 240) h = 240;
    app->layout.w = w;
    app->layout.h = h;
    layout_compute(app);
    memset(app->px.mask, 0, sizeof app->px.mask);
    memset(app->px.cache_mask, 0, sizeof app->px.cache_mask);
    for (int i = 0; i < TM_THUMB_CACHE; i++) app->px.thumbs[i].id = 0;
    tm_app_invalidate(app);
}

void app_buttons_update(tm_app_t *app)
{
    tm_doc_t *d = &app->doc;
    tm_button_t *b = app->layout.buttons;
    int idle = !app->play.playing && !app->kiosk.attract;
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, d, d->cur);
    int skel_ready = sk && tm_sketch_skeleton_complete(sk);
    /* enabled, on, busy; "on" is what is in effect now (no onion skins
     * and no shadow during playback, no shadow without a hint) */
    uint8_t want[TM_BTN_COUNT][3] = {
        [TM_BTN_PEN] = { idle, app->pen.tool == TM_UI_TOOL_PEN, 0 },
        [TM_BTN_ERASER] = { idle, app->pen.tool == TM_UI_TOOL_ERASER, 0 },
        [TM_BTN_UNDO] = { idle && tm_doc_can_undo(d), 0, 0 },
        [TM_BTN_REDO] = { idle && tm_doc_can_redo(d), 0, 0 },
        [TM_BTN_ONION] = { idle, (uint8_t)(app->pen.onion && !app->play.playing), 0 },
        [TM_BTN_PLAY] = { tm_doc_frame_count(d) > 1 || app->play.playing, (uint8_t)app->play.playing, 0 },
        [TM_BTN_ADD] = { idle && tm_doc_frame_count(d) < TM_MAX_FRAMES, 0, 0 },
        [TM_BTN_DUP] = { idle && tm_doc_frame_count(d) < TM_MAX_FRAMES, 0, 0 },
        [TM_BTN_DEL] = { idle && (tm_doc_frame_count(d) > 1 || tm_doc_frame_at(d, 0)->n > 0), 0, 0 },
        [TM_BTN_SAVE] = { idle && app->cfg.export_folder && !app->export.running && app_doc_has_ink(app), 0,
                          (uint8_t)app->export.running },
        [TM_BTN_PREV] = { idle && d->cur > 0, 0, 0 },
        [TM_BTN_NEXT] = { idle && d->cur + 1 < tm_doc_frame_count(d), 0, 0 },
        [TM_BTN_SKELETON] = { idle, app->pen.mode == TM_MODE_MARK, 0 },
        [TM_BTN_GUESS] = { idle && tm_doc_frame_at(d, d->cur)->n > 0, 0, (uint8_t)app->moving.guess_pending },
        [TM_BTN_HINT] = { idle && app->hint.ready, 0, (uint8_t)app->hint.wanted },
        [TM_BTN_SHOWHINT] = { idle && app->hint.have, (uint8_t)(app->hint.show && app->hint.have), 0 },
        [TM_BTN_MOTION] = { idle && app->moving.anim.n_labels > 0, (uint8_t)app->moving.chooser.open, 0 },
        [TM_BTN_TRAVEL] = { idle && app->moving.anim.n_labels > 0, (uint8_t)app->moving.anim.travel, 0 },
        [TM_BTN_RIG] = { idle && skel_ready, (uint8_t)app->moving.rig_view, 0 },
        [TM_BTN_FIXRIG] = { idle && skel_ready, app->pen.mode == TM_MODE_FIXRIG, 0 },
        [TM_BTN_NEXTPOSE] = { idle && skel_ready && app->moving.anim.n_labels > 0, 0, 0 },
        [TM_BTN_FILL] = { idle && skel_ready && app->moving.anim.n_labels > 0, 0, 0 },
    };
    for (int i = 0; i < TM_BTN_COUNT; i++) {
        if (b[i].enabled != want[i][0] || b[i].toggled != want[i][1] || b[i].busy != want[i][2]) {
            b[i].enabled = want[i][0];
            b[i].toggled = want[i][1];
            b[i].busy = want[i][2];
            app_dirty_add(app, b[i].r);
        }
    }
    b[TM_BTN_PLAY].label = app->play.playing ? "\xe2\x96\xa0 Stop" : "\xe2\x96\xb6 Play";
    b[TM_BTN_TRAVEL].label = app->moving.anim.travel ? "Travel" : "In place";
    char ml[sizeof app->moving.motion_label], name[48] = "none";
    if (app->moving.anim.n_labels) app_motion_name(tm_animate_label(&app->moving.anim), name, sizeof name);
    snprintf(ml, sizeof ml, "Motion: %s", name);
    if (strcmp(ml, app->moving.motion_label)) {
        memcpy(app->moving.motion_label, ml, sizeof ml);
        app_dirty_add(app, b[TM_BTN_MOTION].r);
    }
    b[TM_BTN_MOTION].label = app->moving.motion_label;
    snprintf(app->moving.fill_label, sizeof app->moving.fill_label, "Fill %d", app->cfg.fill_frames ? app->cfg.fill_frames : 4);
    b[TM_BTN_FILL].label = app->moving.fill_label;
}

void app_button_activate(tm_app_t *app, int id)
{
    tm_doc_t *d = &app->doc;
    if (!app->layout.buttons[id].enabled || app->layout.buttons[id].busy) {
        /* a grey button says why when tapped (a full animation included:
         * design §3, a full pool is told, never a silent drop) */
        const char *why = app_button_reason(app, id);
        if (why) tm_app_say(app, why);
        return;
    }
    if (app->play.playing && id != TM_BTN_PLAY) return;
    switch ((tm_button_id_t)id) {
    case TM_BTN_PEN: app->pen.tool = TM_UI_TOOL_PEN; break;
    case TM_BTN_ERASER: app->pen.tool = TM_UI_TOOL_ERASER; break;
    case TM_BTN_UNDO:
        app_report(app, tm_doc_undo(d));
        app_frame_changed(app);
        break;
    case TM_BTN_REDO: app_report(app, tm_doc_redo(d)); app_frame_changed(app); break;
    case TM_BTN_ONION: app->pen.onion = !app->pen.onion; app_canvas_invalidate(app); break;
    case TM_BTN_PLAY:
        if (app->play.playing) app_play_stop(app);
        else if (tm_doc_frame_count(d) > 1) {
            app->play.playing = 1;
            app->msg.text[0] = 0;   /* the bar says "Playing — tap Stop" */
            app->play.return_frame = d->cur;
            d->cur = 0;
            app->play.next_ms = app->now + 1000u / (uint32_t)d->fps;
            app_frame_changed(app);
        }
        break;
    case TM_BTN_SAVE: app_export_begin(app); break;
    case TM_BTN_SKELETON: app_mark_toggle(app); break;
    case TM_BTN_GUESS: app_skeleton_guess(app); break;
    case TM_BTN_HINT: app_hint_request(app, NULL); app->hint.show = 1; break;
    case TM_BTN_SHOWHINT: app->hint.show = !app->hint.show; app_canvas_invalidate(app); break;
    case TM_BTN_MOTION: app_chooser_open(app); break;
    case TM_BTN_TRAVEL: app->moving.anim.travel = !app->moving.anim.travel; break;
    case TM_BTN_RIG:
        if (app->moving.rig_view) { app->moving.rig_view = 0; app_canvas_invalidate(app); }
        else { app->pen.mode = TM_MODE_DRAW; app_rig_now(app, 1); }
        app_dirty_add(app, app->layout.figure_box);
        break;
    case TM_BTN_FIXRIG:
        if (app->pen.mode == TM_MODE_FIXRIG) { app->pen.mode = TM_MODE_DRAW; app->moving.rig_view = 0; }
        else { app_rig_now(app, 1); if (app->moving.rig_view) app->pen.mode = TM_MODE_FIXRIG; }
        app->moving.fix_stroke = -1;
        app_canvas_invalidate(app);
        app_dirty_add(app, app->layout.figure_box);
        break;
    case TM_BTN_NEXTPOSE: app_anim_next(app, 1); break;
    case TM_BTN_FILL: app_anim_next(app, app->cfg.fill_frames ? app->cfg.fill_frames : 4); break;
    case TM_BTN_ADD: app_report(app, tm_doc_frame_add(d)); app_frame_changed(app); break;
    case TM_BTN_DUP: app_report(app, tm_doc_frame_duplicate(d)); app_frame_changed(app); break;
    case TM_BTN_DEL: app_report(app, tm_doc_frame_delete(d)); app_frame_changed(app); break;
    case TM_BTN_PREV: if (d->cur > 0) { tm_doc_frame_goto(d, d->cur - 1); app_frame_changed(app); } break;
    case TM_BTN_NEXT: tm_doc_frame_goto(d, d->cur + 1); app_frame_changed(app); break;
    case TM_BTN_COUNT: break;
    }
    /* the button itself (its press shown); the others repaint when their
     * state or label changes (app_buttons_update) */
    app_dirty_add(app, app->layout.buttons[id].r);
}

const char *app_button_reason(const tm_app_t *app, int id)
{
    const tm_doc_t *d = &app->doc;
    const tm_button_t *b = &app->layout.buttons[id];
    if (app->kiosk.attract) return NULL;
    if (b->busy) return id == TM_BTN_SAVE ? "Still saving your animation\xe2\x80\xa6"
                      : id == TM_BTN_GUESS ? "Still fitting the skeleton\xe2\x80\xa6" : "Still working on the hint\xe2\x80\xa6";
    if (app->play.playing && id != TM_BTN_PLAY) return "Playing \xe2\x80\x94 tap Stop first.";
    int hints = id == TM_BTN_HINT || id == TM_BTN_MOTION || id == TM_BTN_TRAVEL;
    if (hints && app->msg.no_db[0]) return app->msg.no_db;
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton((tm_animate_t *)&app->moving.anim, d, d->cur);
    int skel_ready = sk && tm_sketch_skeleton_complete(sk);
    switch ((tm_button_id_t)id) {
    case TM_BTN_UNDO: return "Nothing to undo yet.";
    case TM_BTN_REDO: return "Nothing to redo: Redo brings back what Undo took away.";
    case TM_BTN_PLAY: return "One frame cannot play: add frames with + New or Next frame first.";
    case TM_BTN_ADD: case TM_BTN_DUP: return tm_doc_status_text(TM_DOC_FULL_FRAMES);
    case TM_BTN_DEL: return "Nothing to delete: this is the only frame and it is empty.";
    case TM_BTN_SAVE:
        if (!app->cfg.export_folder) return "Saving is switched off on this station.";
        return "Draw something first: there is nothing to save yet.";
    case TM_BTN_PREV: return "This is the first frame.";
    case TM_BTN_NEXT: return "This is the last frame: tap + New or Next frame to add one.";
    case TM_BTN_GUESS: return "Draw a figure first: Guess skeleton fits the skeleton to your drawing.";
    case TM_BTN_HINT: return "Hints are not ready on this station.";
    case TM_BTN_SHOWHINT: return "No hint for this frame yet: draw, then tap Hint.";
    case TM_BTN_MOTION: case TM_BTN_TRAVEL: return "The hint database has no motions.";
    case TM_BTN_RIG: case TM_BTN_FIXRIG:
        return skel_ready ? NULL : "Mark the skeleton first: tap Skeleton.";
    case TM_BTN_NEXTPOSE: case TM_BTN_FILL:
        if (!skel_ready) return "Mark the skeleton first: tap Skeleton.";
        return app->msg.no_db[0] ? app->msg.no_db : "The hint database has no motions.";
    default: return NULL;
    }
}

void app_key_action(tm_app_t *app, int key)
{
    static const int map[][2] = {
        { TM_KEY_UNDO, TM_BTN_UNDO }, { TM_KEY_REDO, TM_BTN_REDO }, { TM_KEY_NEXT_FRAME, TM_BTN_NEXT },
        { TM_KEY_PREV_FRAME, TM_BTN_PREV }, { TM_KEY_ADD_FRAME, TM_BTN_ADD }, { TM_KEY_DUP_FRAME, TM_BTN_DUP },
        { TM_KEY_DELETE_FRAME, TM_BTN_DEL }, { TM_KEY_PLAY, TM_BTN_PLAY }, { TM_KEY_ERASER, TM_BTN_ERASER },
        { TM_KEY_PEN, TM_BTN_PEN }, { TM_KEY_ONION, TM_BTN_ONION },
    };
    app_buttons_update(app);
    for (unsigned i = 0; i < sizeof map / sizeof map[0]; i++)
        if (map[i][0] == key) app_button_activate(app, map[i][1]);
    if (key == TM_KEY_SAVE) app_save_now(app);
    if (key == TM_KEY_ESCAPE && !app->cfg.kiosk) app->quit = 1;
}
