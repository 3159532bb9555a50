/* app.c — the drawing station: layout, tools, frames, playback, saving,
 * and the composition of the screen from dirty rectangles.
 *
 * Pixels: the canvas is composed into a cache (paper, onion skins, the
 * current frame's finished strokes); the framebuffer gets the cache plus the
 * stroke being drawn plus the interface.  A pen move therefore redraws only
 * the rectangle around its new segment (style.md §3).  Finishing a stroke
 * blends just that stroke into the cache; undo, frame changes and playback
 * re-compose the cache. */
#include "app.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

/* ---- colours ------------------------------------------------------------ */
#define COL_BG        0xe9e5ddu
#define COL_PAPER     0xffffffu
#define COL_INK       0x1b1b1fu
#define COL_ONION_PREV 0xd9453bu
#define COL_ONION_NEXT 0x2f7fd6u
#define COL_BUTTON    0xfbfaf7u
#define COL_BUTTON_ON 0x2f5f96u
#define COL_BUTTON_DOWN 0xc9d6e6u
#define COL_BORDER    0xa8a39au
#define COL_TEXT      0x26262bu
#define COL_TEXT_OFF  0xa5a29cu
#define COL_MSG_BG    0xfff3c4u
#define ONION_ALPHA   80u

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

static tm_image_t fb_image(tm_app_t *app)
{
    return (tm_image_t){ app->px.fb, app->layout.w, app->layout.h, app->layout.w };
}

static tm_image_t cache_image(tm_app_t *app)
{
    return (tm_image_t){ app->px.cache, app->layout.canvas.w, app->layout.canvas.h, app->layout.canvas.w };
}

/* ---- dirty rectangles ------------------------------------------------------ */
static void dirty_add(tm_app_t *app, tm_rect_t r)
{
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, app->layout.w, app->layout.h });
    if (tm_rect_empty(r)) return;
    /* Merge with an overlapping rectangle when the union wastes little. */
    for (int i = 0; i < app->dirty.n; i++) {
        tm_rect_t u = tm_rect_union(app->dirty.rects[i], r);
        long area = (long)u.w * u.h;
        long sum = (long)app->dirty.rects[i].w * app->dirty.rects[i].h + (long)r.w * r.h;
        if (!tm_rect_empty(tm_rect_intersect(app->dirty.rects[i], r)) || area <= sum * 5 / 4) {
            app->dirty.rects[i] = u;
            return;
        }
    }
    if (app->dirty.n < TM_MAX_DIRTY) {
        app->dirty.rects[app->dirty.n++] = r;
        return;
    }
    /* Too many: fold everything into one. */
    for (int i = 1; i < app->dirty.n; i++) app->dirty.rects[0] = tm_rect_union(app->dirty.rects[0], app->dirty.rects[i]);
    app->dirty.rects[0] = tm_rect_union(app->dirty.rects[0], r);
    app->dirty.n = 1;
}

void tm_app_invalidate(tm_app_t *app)
{
    app->dirty.n = 0;
    dirty_add(app, (tm_rect_t){ 0, 0, app->layout.w, app->layout.h });
    app->dirty.canvas_stale = 1;
    app->dirty.strip_stale = 1;
}

static void canvas_invalidate(tm_app_t *app)
{
    app->dirty.canvas_stale = 1;
    dirty_add(app, app->layout.canvas);
}

static void strip_invalidate(tm_app_t *app)
{
    app->dirty.strip_stale = 1;
    dirty_add(app, app->layout.strip);
}

static void buttons_invalidate(tm_app_t *app)
{
    for (int i = 0; i < TM_BTN_COUNT; i++) dirty_add(app, app->layout.buttons[i].r);
}

void tm_app_say(tm_app_t *app, const char *sentence)
{
    size_t n = strlen(sentence);
    if (n >= sizeof app->msg.text) n = sizeof app->msg.text - 1;
    memcpy(app->msg.text, sentence, n);
    app->msg.text[n] = 0;
    app->msg.until = 0;   /* the next tick starts its time */
    dirty_add(app, app->layout.message_bar);
}

/* ---- layout ------------------------------------------------------------------ */
static void layout(tm_app_t *app)
{
    int W = app->layout.w, H = app->layout.h;
    float u = (float)H / 800.0f;
    if ((float)W / 1280.0f < u) u = (float)W / 1280.0f;
    if (u < 0.6f) u = 0.6f;
    app->layout.ui = u;
    int m = (int)(12 * u), col = (int)(180 * u), bh = (int)(70 * u), gap = (int)(10 * u);
    int title_h = (int)(56 * u);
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
    for (unsigned i = 0; i < sizeof left / sizeof left[0]; i++)
        app->layout.buttons[left[i]].r = (tm_rect_t){ m, y0 + (int)i * (bh + gap), col, bh };
    /* the frame strip: label, frame buttons, thumbnails */
    int sb = TM_THUMB_SIZE, sy = app->layout.strip.y + (app->layout.strip.h - sb) / 2, x = app->layout.strip.x;
    app->layout.strip_label = (tm_rect_t){ x, app->layout.strip.y, (int)(130 * u), app->layout.strip.h };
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
    layout(app);
    memset(app->px.mask, 0, sizeof app->px.mask);
    memset(app->px.cache_mask, 0, sizeof app->px.cache_mask);
    for (int i = 0; i < TM_THUMB_CACHE; i++) app->px.thumbs[i].id = 0;
    tm_app_invalidate(app);
}

/* ---- button states ------------------------------------------------------------- */
static void buttons_update(tm_app_t *app)
{
    tm_doc_t *d = &app->doc;
    tm_button_t *b = app->layout.buttons;
    int idle = !app->play.playing && !app->kiosk.attract;
    const tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, d, d->cur);
    int skel_ready = sk && tm_sketch_skeleton_complete(sk);
    float guess[TM_DB_POSE_JOINTS][2];
    uint8_t want[TM_BTN_COUNT][2] = {
        [TM_BTN_PEN] = { idle, app->pen.tool == TM_UI_TOOL_PEN },
        [TM_BTN_ERASER] = { idle, app->pen.tool == TM_UI_TOOL_ERASER },
        [TM_BTN_UNDO] = { idle && tm_doc_can_undo(d), 0 },
        [TM_BTN_REDO] = { idle && tm_doc_can_redo(d), 0 },
        [TM_BTN_ONION] = { idle, (uint8_t)app->pen.onion },
        [TM_BTN_PLAY] = { tm_doc_frame_count(d) > 1 || app->play.playing, (uint8_t)app->play.playing },
        [TM_BTN_ADD] = { idle && tm_doc_frame_count(d) < TM_MAX_FRAMES, 0 },
        [TM_BTN_DUP] = { idle && tm_doc_frame_count(d) < TM_MAX_FRAMES, 0 },
        [TM_BTN_DEL] = { idle && (tm_doc_frame_count(d) > 1 || tm_doc_frame_at(d, 0)->n > 0), 0 },
        [TM_BTN_SAVE] = { idle && app->cfg.export_folder && !app->export.running, (uint8_t)app->export.running },
        [TM_BTN_PREV] = { idle && d->cur > 0, 0 },
        [TM_BTN_NEXT] = { idle && d->cur + 1 < tm_doc_frame_count(d), 0 },
        [TM_BTN_SKELETON] = { idle, app->pen.mode == TM_MODE_MARK },
        [TM_BTN_GUESS] = { idle && app->hint.have && tm_hint_pose(&app->hint.engine, (float (*)[2])guess) > 0, 0 },
        [TM_BTN_HINT] = { idle && app->hint.ready, (uint8_t)app->hint.wanted },
        [TM_BTN_SHOWHINT] = { idle && app->hint.have, (uint8_t)app->hint.show },
        [TM_BTN_MOTION] = { idle && app->moving.anim.n_labels > 1, 0 },
        [TM_BTN_TRAVEL] = { idle && app->moving.anim.n_labels > 0, (uint8_t)app->moving.anim.travel },
        [TM_BTN_RIG] = { idle && skel_ready, (uint8_t)app->moving.rig_view },
        [TM_BTN_FIXRIG] = { idle && skel_ready, app->pen.mode == TM_MODE_FIXRIG },
        [TM_BTN_NEXTPOSE] = { idle && skel_ready && app->moving.anim.n_labels > 0, 0 },
        [TM_BTN_FILL] = { idle && skel_ready && app->moving.anim.n_labels > 0, 0 },
    };
    for (int i = 0; i < TM_BTN_COUNT; i++) {
        if (b[i].enabled != want[i][0] || b[i].toggled != want[i][1]) {
            b[i].enabled = want[i][0];
            b[i].toggled = want[i][1];
            dirty_add(app, b[i].r);
        }
    }
    b[TM_BTN_PLAY].label = app->play.playing ? "\xe2\x96\xa0 Stop" : "\xe2\x96\xb6 Play";
    b[TM_BTN_TRAVEL].label = app->moving.anim.travel ? "Travel" : "In place";
    char ml[sizeof app->moving.motion_label];
    snprintf(ml, sizeof ml, "Motion: %s", app->moving.anim.n_labels ? tm_anim_label(&app->moving.anim) : "none");
    if (strcmp(ml, app->moving.motion_label)) {
        memcpy(app->moving.motion_label, ml, sizeof ml);
        dirty_add(app, b[TM_BTN_MOTION].r);
    }
    b[TM_BTN_MOTION].label = app->moving.motion_label;
    snprintf(app->moving.fill_label, sizeof app->moving.fill_label, "Fill %d", app->cfg.fill_frames ? app->cfg.fill_frames : 4);
    b[TM_BTN_FILL].label = app->moving.fill_label;
}

/* ---- bones ------------------------------------------------------------------ */
static uint32_t bone_colour(int bone)
{
    static const uint32_t pal[] = { 0x7a5230u, 0x9a6b3fu, 0xb8863bu, 0xd0452fu, 0xe07b39u, 0xe8b23au,
                                    0x2f7fd6u, 0x4aa3dfu, 0x7cc4eau, 0x2e9e5bu, 0x57c27au, 0x97d99fu,
                                    0x8e44adu, 0xb072c8u, 0xd3a4e0u };
    return pal[(unsigned)bone % (sizeof pal / sizeof pal[0])];
}

/* ---- the static hint ---------------------------------------------------------- */
#define COL_HINT 0x3f6fb0u

/* The shadow under the strokes: the hint image (300×300) sampled
 * bilinearly at canvas resolution, faint and tinted. */
static void hint_layer(tm_app_t *app, tm_image_t *img, tm_rect_t r)
{
    const uint8_t *h = app->hint.px;
    float k = (float)TM_HINT_SIZE / (float)img->w;
    for (int y = r.y; y < r.y + r.h; y++) {
        float fy = ((float)y + 0.5f) * k - 0.5f;
        int y0 = (int)fy;
        float wy = fy - (float)y0;
        if (y0 < 0) { y0 = 0; wy = 0; }
        int y1 = y0 + 1 < TM_HINT_SIZE ? y0 + 1 : y0;
        uint32_t *row = img->px + (size_t)y * img->stride;
        for (int x = r.x; x < r.x + r.w; x++) {
            float fx = ((float)x + 0.5f) * k - 0.5f;
            int x0 = (int)fx;
            float wx = fx - (float)x0;
            if (x0 < 0) { x0 = 0; wx = 0; }
            int x1 = x0 + 1 < TM_HINT_SIZE ? x0 + 1 : x0;
            float v = (1 - wy) * ((1 - wx) * h[y0 * TM_HINT_SIZE + x0] + wx * h[y0 * TM_HINT_SIZE + x1]) +
                      wy * ((1 - wx) * h[y1 * TM_HINT_SIZE + x0] + wx * h[y1 * TM_HINT_SIZE + x1]);
            unsigned a = (unsigned)(v * 0.55f);   /* faint: the visitor's strokes stay on top */
            if (a) row[x] = tm_render_blend(row[x], COL_HINT, a);
        }
    }
}

/* Queues a hint update for the current frame: the query image is drawn
 * again where the frame changed, and the engine works on it in slices. */
static void hint_request(tm_app_t *app, const float *bbox)
{
    if (!app->hint.ready) return;
    const tm_frame_t *f = tm_doc_frame_at(&app->doc, app->doc.cur);
    tm_edgemap_rect_t dirty;
    if (bbox && app->hint.frame == app->doc.order[app->doc.cur]) {
        dirty = tm_hint_rect_from_doc(bbox);
        tm_hint_render_query_rect(&app->doc, f, dirty, app->hint.query);
    } else {
        tm_hint_render_query(&app->doc, f, app->hint.query);
        dirty = (tm_edgemap_rect_t){ 0, 0, TM_HINT_SIZE, TM_HINT_SIZE };
    }
    app->hint.frame = app->doc.order[app->doc.cur];
    app->hint.frame_version = f->version;
    tm_hint_begin_update(&app->hint.engine, app->hint.query, dirty);
    app->hint.wanted = 1;
}

/* One slice of hint work per display frame (design §8). */
static void hint_work(tm_app_t *app)
{
    if (!app->hint.wanted) return;
    if (!tm_hint_step(&app->hint.engine, TM_HINT_SLICE_UNITS)) return;
    app->hint.wanted = 0;
    const uint8_t *img = tm_hint_image(&app->hint.engine);
    if (img) memcpy(app->hint.px, img, sizeof app->hint.px);
    else memset(app->hint.px, 0, sizeof app->hint.px);
    app->hint.have = img != NULL;
    if (!img) tm_app_say(app, "No figure in the database looks like this drawing yet; draw a little more.");
    canvas_invalidate(app);
    dirty_add(app, app->layout.hint_box);
}

static void hint_box_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t b = app->layout.hint_box;
    if (app->pen.mode == TM_MODE_MARK || tm_rect_empty(b) || !app->hint.have) return;
    tm_rect_t c = tm_rect_intersect(b, clip);
    if (tm_rect_empty(c)) return;
    for (int y = c.y; y < c.y + c.h; y++) {
        uint32_t *row = img->px + (size_t)y * img->stride;
        int hy = (y - b.y) * TM_HINT_SIZE / b.h;
        for (int x = c.x; x < c.x + c.w; x++) {
            int hx = (x - b.x) * TM_HINT_SIZE / b.w;
            unsigned v = app->hint.px[hy * TM_HINT_SIZE + hx];
            row[x] = tm_render_blend(COL_PAPER, COL_HINT, v);
        }
    }
    tm_render_frame_rect(img, b, 1, COL_BORDER, clip);
}

/* ---- the canvas cache -------------------------------------------------------------- */
static void canvas_compose(tm_app_t *app, tm_rect_t r)
{
    tm_image_t img = cache_image(app);
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, img.w, img.h });
    if (tm_rect_empty(r)) return;
    tm_render_fill(&img, r, COL_PAPER);
    tm_doc_t *d = &app->doc;
    if (app->pen.onion && !app->play.playing) {
        if (d->cur > 0)
            tm_render_frame_strokes(&img, app->px.cache_mask, d, tm_doc_frame_at(d, d->cur - 1),
                                    app->layout.to_cache, r, COL_ONION_PREV, ONION_ALPHA);
        if (d->cur + 1 < d->n_frames)
            tm_render_frame_strokes(&img, app->px.cache_mask, d, tm_doc_frame_at(d, d->cur + 1),
                                    app->layout.to_cache, r, COL_ONION_NEXT, ONION_ALPHA);
    }
    if (app->hint.show && app->hint.have && !app->play.playing) hint_layer(app, &img, r);
    const tm_frame_t *f = tm_doc_frame_at(d, d->cur);
    if (app->moving.rig_view && app->moving.anim.rig.frame_index == d->cur && app->moving.anim.rig.n_strokes) {
        /* the Rig view: each stroke in the colour of the bone that moves it */
        for (uint32_t i = 0; i < f->n; i++) {
            const tm_stroke_t *st = tm_doc_stroke_c(d, f->strokes[i]);
            int bone = tm_rig_stroke_dominant_bone(&app->moving.anim.rig, i);
            uint32_t col = i == (uint32_t)app->moving.fix_stroke ? 0xff2020u : bone >= 0 ? bone_colour(bone) : COL_INK;
            tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(d, st), st->n_samples, st->width,
                             app->layout.to_cache, r, col, 255);
        }
    } else {
        tm_render_frame_strokes(&img, app->px.cache_mask, d, f, app->layout.to_cache, r, COL_INK, 255);
    }
}

static void canvas_dirty_doc(tm_app_t *app, const float *bb)
{
    tm_rect_t r = tm_render_doc_rect(bb, app->layout.to_cache, 2);
    app->dirty.canvas = tm_rect_union(app->dirty.canvas, r);
}

static void canvas_update(tm_app_t *app)
{
    if (app->dirty.canvas_stale) {
        canvas_compose(app, (tm_rect_t){ 0, 0, app->layout.canvas.w, app->layout.canvas.h });
        app->dirty.canvas_stale = 0;
        app->dirty.canvas = (tm_rect_t){ 0, 0, 0, 0 };
        dirty_add(app, app->layout.canvas);
    } else if (!tm_rect_empty(app->dirty.canvas)) {
        canvas_compose(app, app->dirty.canvas);
        tm_rect_t s = app->dirty.canvas;
        s.x += app->layout.canvas.x;
        s.y += app->layout.canvas.y;
        dirty_add(app, s);
        app->dirty.canvas = (tm_rect_t){ 0, 0, 0, 0 };
    }
}

/* ---- frame strip ------------------------------------------------------------------------ */
static int strip_slots(const tm_app_t *app)
{
    int cell = TM_THUMB_SIZE + (int)(10 * app->layout.ui);
    int n = (app->layout.strip.x + app->layout.strip.w - app->layout.strip_thumbs_x) / cell;
    return n < 1 ? 1 : n;
}

static tm_rect_t strip_cell(const tm_app_t *app, int slot)
{
    int cell = TM_THUMB_SIZE + (int)(10 * app->layout.ui);
    int x0 = app->layout.strip_thumbs_x;
    return (tm_rect_t){ x0 + slot * cell, app->layout.strip.y + (app->layout.strip.h - TM_THUMB_SIZE) / 2,
                        TM_THUMB_SIZE, TM_THUMB_SIZE };
}

static void strip_scroll(tm_app_t *app)
{
    int slots = strip_slots(app), cur = (int)app->doc.cur, first = app->layout.strip_first;
    if (cur < first) first = cur;
    if (cur >= first + slots) first = cur - slots + 1;
    int n = (int)tm_doc_frame_count(&app->doc);
    if (first > n - slots) first = n - slots;
    if (first < 0) first = 0;
    if (first != app->layout.strip_first) {
        app->layout.strip_first = first;
        strip_invalidate(app);
    }
}

/* The thumbnail of a frame, drawn on demand and cached by frame version. */
static const uint32_t *thumb_get(tm_app_t *app, uint32_t index)
{
    tm_frame_t *f = tm_doc_frame_at(&app->doc, index);
    tm_frame_id_t id = app->doc.order[index];
    tm_thumb_t *free_slot = &app->px.thumbs[0];
    uint32_t oldest = UINT32_MAX;
    for (int i = 0; i < TM_THUMB_CACHE; i++) {
        tm_thumb_t *t = &app->px.thumbs[i];
        if (t->id == id && t->version == f->version) {
            t->n_frames_seen = (int)++app->px.thumb_clock;
            return t->px;
        }
        if ((uint32_t)t->n_frames_seen < oldest) { oldest = (uint32_t)t->n_frames_seen; free_slot = t; }
    }
    tm_thumb_t *t = free_slot;
    t->id = id;
    t->version = f->version;
    t->n_frames_seen = (int)++app->px.thumb_clock;
    tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
    tm_rect_t all = { 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE };
    tm_render_fill(&img, all, COL_PAPER);
    /* Strokes at thumbnail scale, a little heavier so they stay visible. */
    tm_xform_t xf = { (float)TM_THUMB_SIZE / TM_DOC_SIZE, 0, 0 };
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
        if (s) tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(&app->doc, s), s->n_samples,
                                s->width * 2.0f, xf, all, COL_INK, 255);
    }
    return t->px;
}

static void strip_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t r = tm_rect_intersect(app->layout.strip, clip);
    if (tm_rect_empty(r)) return;
    char label[64];
    snprintf(label, sizeof label, "Frame %u of %u", app->doc.cur + 1, tm_doc_frame_count(&app->doc));
    tm_text_draw_centred(&app->text, TM_FONT_SMALL, label, app->layout.strip_label, COL_TEXT, img->px, img->stride, clip);
    int slots = strip_slots(app), n = (int)tm_doc_frame_count(&app->doc);
    for (int s = 0; s < slots && app->layout.strip_first + s < n; s++) {
        uint32_t index = (uint32_t)(app->layout.strip_first + s);
        tm_rect_t c = strip_cell(app, s);
        tm_rect_t outer = { c.x - 4, c.y - 4, c.w + 8, c.h + 8 };
        if (tm_rect_empty(tm_rect_intersect(outer, clip))) continue;
        const uint32_t *px = thumb_get(app, index);
        tm_rect_t ci = tm_rect_intersect(c, clip);
        for (int y = ci.y; y < ci.y + ci.h; y++)
            memcpy(img->px + (size_t)y * img->stride + ci.x,
                   px + (size_t)(y - c.y) * TM_THUMB_SIZE + (ci.x - c.x), (size_t)ci.w * 4);
        int cur = index == app->doc.cur;
        tm_render_frame_rect(img, outer, cur ? 4 : 1, cur ? COL_BUTTON_ON : COL_BORDER, clip);
    }
}

/* ---- composition of one screen rectangle ------------------------------------------- */
static void button_draw(tm_app_t *app, tm_image_t *img, const tm_button_t *b, tm_rect_t clip)
{
    if (tm_rect_empty(tm_rect_intersect(b->r, clip))) return;
    int rad = (int)(12 * app->layout.ui);
    tm_render_round_rect(img, b->r, rad, COL_BORDER, clip);
    tm_rect_t in = { b->r.x + 2, b->r.y + 2, b->r.w - 4, b->r.h - 4 };
    uint32_t fill = b->toggled ? COL_BUTTON_ON : b->pressed ? COL_BUTTON_DOWN : COL_BUTTON;
    tm_render_round_rect(img, in, rad - 2, fill, clip);
    uint32_t tc = !b->enabled ? COL_TEXT_OFF : b->toggled ? 0xffffffu : COL_TEXT;
    tm_text_draw_centred(&app->text, TM_FONT_LABEL, b->label, b->r, tc, img->px, img->stride, clip);
}

/* The current frame's skeleton over the drawing, while marking, fixing
 * the rig or looking at it. */
static void skeleton_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    if (app->pen.mode == TM_MODE_DRAW && !app->moving.rig_view) return;
    const tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int j = tm_skeleton_bones[b].child, p = tm_skeleton_bones[b].parent;
        if (!sk->placed[j] || !sk->placed[p]) continue;
        tm_sample_t seg[2] = { { sk->joints[p][0], sk->joints[p][1], 1, 0 }, { sk->joints[j][0], sk->joints[j][1], 1, 0 } };
        tm_render_stroke(img, app->px.mask, seg, 2, 3.0f, app->layout.to_screen, clip, bone_colour(b), 170);
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!sk->placed[j]) continue;
        tm_sample_t dot = { sk->joints[j][0], sk->joints[j][1], 1, 0 };
        tm_render_stroke(img, app->px.mask, &dot, 1, 9.0f, app->layout.to_screen, clip, j == app->moving.drag_joint ? 0xd0452fu : 0x2f5f96u, 220);
    }
}

/* The next joint to tap, for marking: a small standing figure with that
 * joint lit, and its name. */
static int next_joint(const tm_app_t *app)
{
    const tm_sketch_skeleton_t *sk = tm_anim_skeleton((tm_anim_t *)&app->moving.anim, &app->doc, app->doc.cur);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        int j = tm_skeleton_tap_order[k];
        if (!sk || !sk->placed[j]) return j;
    }
    return -1;
}

static void figure_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t box = app->layout.figure_box;
    if (tm_rect_empty(tm_rect_intersect(box, clip)) || box.h < 60) return;
    if (app->pen.mode != TM_MODE_MARK) {
        if (app->pen.mode == TM_MODE_FIXRIG)
            tm_text_draw_wrapped(&app->text, TM_FONT_SMALL, app->moving.fix_stroke < 0 ? "Tap a stroke, then the bone it belongs to." : "Now tap the bone for the red stroke.",
                                 box, COL_TEXT, img->px, img->stride, clip);
        return;
    }
    /* a neutral standing pose, in a 100 × 100 box, y down */
    static const float pose[TM_JOINT_COUNT][2] = {
        [TM_JOINT_ROOT] = { 50, 52 }, [TM_JOINT_SPINE] = { 50, 32 }, [TM_JOINT_NECK] = { 50, 22 },
        [TM_JOINT_HEAD] = { 50, 10 }, [TM_JOINT_L_SHOULDER] = { 60, 24 }, [TM_JOINT_L_ELBOW] = { 66, 38 },
        [TM_JOINT_L_WRIST] = { 70, 52 }, [TM_JOINT_R_SHOULDER] = { 40, 24 }, [TM_JOINT_R_ELBOW] = { 34, 38 },
        [TM_JOINT_R_WRIST] = { 30, 52 }, [TM_JOINT_L_HIP] = { 56, 54 }, [TM_JOINT_L_KNEE] = { 58, 74 },
        [TM_JOINT_L_ANKLE] = { 60, 94 }, [TM_JOINT_R_HIP] = { 44, 54 }, [TM_JOINT_R_KNEE] = { 42, 74 },
        [TM_JOINT_R_ANKLE] = { 40, 94 },
    };
    int nj = next_joint(app);
    int text_h = (int)(44 * app->layout.ui);
    int fs = box.h - text_h - 8;
    if (fs > box.w) fs = box.w;
    if (fs > (int)(220 * app->layout.ui)) fs = (int)(220 * app->layout.ui);
    tm_xform_t xf = { (float)fs / 100.0f * TM_DOC_SIZE / TM_DOC_SIZE, (float)(box.x + (box.w - fs) / 2), (float)(box.y + text_h) };
    tm_rect_t c = tm_rect_intersect(box, clip);
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int j = tm_skeleton_bones[b].child, p = tm_skeleton_bones[b].parent;
        tm_sample_t seg[2] = { { pose[p][0], pose[p][1], 1, 0 }, { pose[j][0], pose[j][1], 1, 0 } };
        tm_render_stroke(img, app->px.mask, seg, 2, 2.0f, xf, c, 0x8a8780u, 255);
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        tm_sample_t dot = { pose[j][0], pose[j][1], 1, 0 };
        tm_render_stroke(img, app->px.mask, &dot, 1, j == nj ? 9.0f : 4.0f, xf, c, j == nj ? 0xd0452fu : 0x5a5750u, 255);
    }
    char line[96];
    if (nj >= 0) {
        /* the figure faces us: its left is on the screen's right */
        snprintf(line, sizeof line, "Tap the %s", tm_skeleton_joint_name(nj));
    } else {
        snprintf(line, sizeof line, "Skeleton done: drag joints to fix, then Next frame");
    }
    tm_rect_t tb = { box.x, box.y, box.w, text_h };
    tm_text_draw_wrapped(&app->text, TM_FONT_SMALL, line, tb, COL_TEXT, img->px, img->stride, clip);
}

static void operator_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip);

static void compose(tm_app_t *app, tm_rect_t r)
{
    tm_image_t img = fb_image(app);
    tm_render_fill(&img, r, COL_BG);
    /* title and message */
    tm_rect_t brand = { (int)(12 * app->layout.ui), 0, (int)(180 * app->layout.ui), app->layout.title.h };
    tm_text_draw_centred(&app->text, TM_FONT_TITLE, "TraceMove", brand, COL_TEXT, img.px, img.stride, r);
    if (app->msg.text[0]) {
        tm_rect_t mb = { app->layout.message_bar.x, app->layout.message_bar.y + 4, app->layout.message_bar.w, app->layout.message_bar.h - 8 };
        tm_render_round_rect(&img, mb, 8, COL_MSG_BG, r);
        tm_text_draw_wrapped(&app->text, TM_FONT_SMALL, app->msg.text, mb, COL_TEXT, img.px, img.stride, r);
    }
    for (int i = 0; i < TM_BTN_COUNT; i++) button_draw(app, &img, &app->layout.buttons[i], r);
    /* the canvas: cache, then the stroke being drawn, then the eraser ring */
    tm_rect_t c = tm_rect_intersect(app->layout.canvas, r);
    if (!tm_rect_empty(c)) {
        for (int y = c.y; y < c.y + c.h; y++)
            memcpy(img.px + (size_t)y * img.stride + c.x,
                   app->px.cache + (size_t)(y - app->layout.canvas.y) * app->layout.canvas.w + (c.x - app->layout.canvas.x),
                   (size_t)c.w * 4);
        uint32_t n;
        const tm_sample_t *s = tm_doc_draw_samples(&app->doc, &n);
        if (n) tm_render_stroke(&img, app->px.mask, s, n, app->doc.draw_width, app->layout.to_screen, c, COL_INK, 255);
        if (app->pen.hover_valid && app->pen.tool == TM_UI_TOOL_ERASER) {
            float rr = TM_ERASER_RADIUS * app->layout.to_screen.scale;
            tm_sample_t ring[33];
            for (int k = 0; k <= 32; k++) {
                float a = (float)k * 6.2831853f / 32.0f;
                ring[k] = (tm_sample_t){ (app->pen.hover_x + rr * cosf(a) - app->layout.to_screen.ox) / app->layout.to_screen.scale,
                                         (app->pen.hover_y + rr * sinf(a) - app->layout.to_screen.oy) / app->layout.to_screen.scale, 0, 0 };
            }
            tm_render_stroke(&img, app->px.mask, ring, 33, TM_INK_MIN_WIDTH * 1.2f, app->layout.to_screen, c, 0x808080u, 200);
        }
        skeleton_draw(app, &img, c);
    }
    figure_draw(app, &img, r);
    hint_box_draw(app, &img, r);
    operator_draw(app, &img, r);
    tm_rect_t border = { app->layout.canvas.x - 1, app->layout.canvas.y - 1, app->layout.canvas.w + 2, app->layout.canvas.h + 2 };
    tm_render_frame_rect(&img, border, 1, COL_BORDER, r);
    strip_draw(app, &img, r);
}

int tm_app_render(tm_app_t *app, tm_rect_t *rects, int max)
{
    buttons_update(app);
    strip_scroll(app);
    canvas_update(app);
    if (app->dirty.strip_stale) { dirty_add(app, app->layout.strip); app->dirty.strip_stale = 0; }
    int n = 0;
    for (int i = 0; i < app->dirty.n; i++) {
        compose(app, app->dirty.rects[i]);
        if (n < max) rects[n++] = app->dirty.rects[i];
        else rects[max - 1] = tm_rect_union(rects[max - 1], app->dirty.rects[i]);
    }
    app->dirty.n = 0;
    if (n) app->frames_rendered++;
    return n;
}

/* ---- saving ------------------------------------------------------------------------------ */
/* The frames' skeletons travel with the session file. */
static void skeletons_to_io(tm_app_t *app)
{
    tm_session_skeletons_t *k = &app->io.skel;
    memset(k->has, 0, sizeof k->has);
    for (uint32_t f = 0; f < app->doc.n_frames; f++) {
        const tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, f);
        if (!sk) continue;
        k->has[f] = 1;
        k->placed[f] = 0;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            if (sk->placed[j]) k->placed[f] |= 1u << j;
            k->joints[f][j][0] = sk->joints[j][0];
            k->joints[f][j][1] = sk->joints[j][1];
        }
    }
}

static void skeletons_from_io(tm_app_t *app)
{
    const tm_session_skeletons_t *k = &app->io.skel;
    for (uint32_t f = 0; f < app->doc.n_frames; f++) {
        if (!k->has[f]) continue;
        tm_sketch_skeleton_t *sk = tm_anim_skeleton_new(&app->moving.anim, &app->doc, f);
        for (int j = 0; sk && j < TM_JOINT_COUNT; j++) {
            sk->placed[j] = (k->placed[f] >> j) & 1u;
            sk->joints[j][0] = k->joints[f][j][0];
            sk->joints[j][1] = k->joints[f][j][1];
        }
    }
}

static void save_now(tm_app_t *app)
{
    if (!app->cfg.session_path) return;
    char err[400];
    skeletons_to_io(app);
    if (tm_session_save(app->cfg.session_path, &app->doc, &tm_fs_posix, &app->io, err, sizeof err)
        == TM_SESSION_OK)
        app->save.saved_changes = app->doc.changes;
    else {
        tm_app_say(app, err);
        /* try again later, not every frame */
        app->save.saved_changes = app->doc.changes;
        app->save.last_seen_changes = app->doc.changes - 1;
    }
}

void tm_app_shutdown(tm_app_t *app)
{
    tm_stroke_id_t id;
    if (app->doc.drawing) tm_doc_draw_end(&app->doc, &id);
    if (app->doc.change_open) tm_doc_change_end(&app->doc);
    if (app->doc.changes != app->save.saved_changes) save_now(app);
}

/* ---- actions --------------------------------------------------------------------------------- */
static void report(tm_app_t *app, tm_doc_status_t st)
{
    if (st != TM_DOC_OK && st != TM_DOC_NOTHING) tm_app_say(app, tm_doc_status_message(st));
}

static void frame_changed(tm_app_t *app)
{
    canvas_invalidate(app);
    strip_invalidate(app);
    if (!app->play.playing && app->hint.have && app->hint.show) hint_request(app, NULL);
}

static void play_stop(tm_app_t *app)
{
    if (!app->play.playing) return;
    app->play.playing = 0;
    app->doc.cur = app->play.return_frame;
    frame_changed(app);
}

/* "Save": the animation goes to the export folder from a child process,
 * so the codecs' allocations never touch the station's own heap. */
static void export_begin(tm_app_t *app)
{
    char err[512];
    tm_export_opts_t o = { app->cfg.export_folder, TM_EXPORT_ALL,
                           app->cfg.export_size ? app->cfg.export_size : 600, (long long)time(NULL), NULL };
    if (tm_export_start(&app->export.job, &app->doc, &o, err, sizeof err) != 0) {
        tm_app_say(app, err);
        return;
    }
    app->export.running = 1;
    tm_app_say(app, "Saving your animation\xe2\x80\xa6");
}

static void export_check(tm_app_t *app)
{
    if (!app->export.running || !tm_export_poll(&app->export.job)) return;
    app->export.running = 0;
    char msg[900];
    if (app->export.job.ok) snprintf(msg, sizeof msg, "Saved: %s", app->export.job.result);
    else snprintf(msg, sizeof msg, "%s", app->export.job.result);
    tm_app_say(app, msg);
}

/* ---- marking the skeleton ------------------------------------------------------ */
static void mark_untap(tm_app_t *app)
{
    tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    for (int k = TM_JOINT_COUNT - 1; k >= 0; k--) {
        int j = tm_skeleton_tap_order[k];
        if (sk->placed[j]) { sk->placed[j] = 0; break; }
    }
    tm_anim_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
    app->doc.changes++;   /* skeletons are saved with the session */
    dirty_add(app, app->layout.canvas);
    dirty_add(app, app->layout.figure_box);
}

/* A press while marking: grab the nearest joint, or place the next one. */
static void mark_press(tm_app_t *app, tm_sample_t s)
{
    tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) sk = tm_anim_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    /* While joints are left to place, every press places the next one (in
     * a side view both shoulders sit on the neck, both hips on the
     * pelvis: grabbing the nearest would make them impossible to place);
     * once all are placed, a press grabs the nearest joint to move it. */
    float best = next_joint(app) >= 0 ? 0.0f : 16.0f / app->layout.to_screen.scale;   /* 16 px */
    app->moving.drag_joint = -1;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!sk->placed[j]) continue;
        float d = hypotf(sk->joints[j][0] - s.x, sk->joints[j][1] - s.y);
        if (d < best) { best = d; app->moving.drag_joint = j; }
    }
    if (app->moving.drag_joint < 0) {
        int j = next_joint(app);
        if (j < 0) return;
        sk->placed[j] = 1;
        app->moving.drag_joint = j;
        dirty_add(app, app->layout.figure_box);
    }
    sk->joints[app->moving.drag_joint][0] = s.x;
    sk->joints[app->moving.drag_joint][1] = s.y;
    tm_anim_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
    app->doc.changes++;   /* skeletons are saved with the session */
    dirty_add(app, app->layout.canvas);
}

static void mark_drag(tm_app_t *app, tm_sample_t s)
{
    tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk || app->moving.drag_joint < 0) return;
    sk->joints[app->moving.drag_joint][0] = s.x < 0 ? 0 : s.x > TM_DOC_SIZE ? TM_DOC_SIZE : s.x;
    sk->joints[app->moving.drag_joint][1] = s.y < 0 ? 0 : s.y > TM_DOC_SIZE ? TM_DOC_SIZE : s.y;
    app->doc.changes++;
    dirty_add(app, app->layout.canvas);
}

/* Fix rig: the first tap picks the stroke nearest the pen, the second the
 * bone nearest the pen; the stroke is then moved by that bone alone. */
static void fixrig_press(tm_app_t *app, tm_sample_t s)
{
    const tm_frame_t *f = tm_doc_frame_at(&app->doc, app->doc.cur);
    if (app->moving.fix_stroke < 0) {
        float best = 14.0f / app->layout.to_screen.scale;
        for (uint32_t i = 0; i < f->n; i++) {
            const tm_stroke_t *st = tm_doc_stroke_c(&app->doc, f->strokes[i]);
            const tm_sample_t *p = tm_doc_stroke_samples(&app->doc, st);
            for (uint32_t k = 0; k < st->n_samples; k++) {
                float d = hypotf(p[k].x - s.x, p[k].y - s.y);
                if (d < best) { best = d; app->moving.fix_stroke = (int)i; }
            }
        }
    } else {
        const tm_sketch_skeleton_t *sk = tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
        int bone = -1;
        float best = 1e30f;
        for (int b = 0; sk && b < TM_BONE_COUNT; b++) {
            const float *a = sk->joints[tm_skeleton_bones[b].parent], *c = sk->joints[tm_skeleton_bones[b].child];
            float dx = c[0] - a[0], dy = c[1] - a[1], l2 = dx * dx + dy * dy;
            float t = l2 > 0 ? ((s.x - a[0]) * dx + (s.y - a[1]) * dy) / l2 : 0;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            float d = hypotf(a[0] + t * dx - s.x, a[1] + t * dy - s.y);
            if (d < best) { best = d; bone = b; }
        }
        if (bone >= 0 && tm_rig_attach_stroke(&app->moving.anim.rig, &app->doc, (uint32_t)app->moving.fix_stroke, bone) == TM_RIG_OK) {
            char msg[120];
            snprintf(msg, sizeof msg, "That stroke now moves with the bone to the %s.",
                     tm_skeleton_joint_name(tm_skeleton_bones[bone].child));
            tm_app_say(app, msg);
            app->doc.changes++;
        }
        app->moving.fix_stroke = -1;
    }
    canvas_invalidate(app);
    dirty_add(app, app->layout.figure_box);
}

/* "Guess skeleton": the blended pose of the figures behind the hint, as a
 * skeleton to adjust (design §1 step 3, beyond the paper). */
static void skeleton_guess(tm_app_t *app)
{
    float j[TM_DB_POSE_JOINTS][2];
    if (tm_hint_pose(&app->hint.engine, j) <= 0) return;
    tm_sketch_skeleton_t *sk = tm_anim_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk->joints[k][0] = j[k][0];
        sk->joints[k][1] = j[k][1];
        sk->placed[k] = 1;
    }
    app->pen.mode = TM_MODE_MARK;
    tm_app_say(app, "Here is a guess from the hint: drag the joints onto your drawing.");
    canvas_invalidate(app);
    dirty_add(app, app->layout.figure_box);
}

/* ---- the moving hint's buttons ----------------------------------------------- */
static void anim_report(tm_app_t *app, tm_anim_status_t st, tm_doc_status_t ds)
{
    if (st == TM_ANIM_DOC_FULL && ds != TM_DOC_OK) tm_app_say(app, tm_doc_status_message(ds));
    else if (st != TM_ANIM_OK) tm_app_say(app, tm_anim_status_text(st));
}

static void anim_next(tm_app_t *app, int n)
{
    tm_doc_status_t ds;
    tm_moving_match_t m;
    memset(&m, 0, sizeof m);
    tm_anim_status_t st = tm_anim_next_frames(&app->moving.anim, &app->doc, n, &ds, &m);
    anim_report(app, st, ds);
    if (st == TM_ANIM_OK) {
        char msg[160];
        const tm_motion_ref_t *c = &app->moving.anim.clips[m.clip];
        snprintf(msg, sizeof msg, "%s, %s view%s, facing %s: edit this frame, or go on with Next frame.",
                 c->label, tm_moving_hint_view_name(m.view_class), c->mirrored ? " (mirrored)" : "",
                 m.facing_right ? "right" : "left");
        if (msg[0] >= 'a' && msg[0] <= 'z') msg[0] = (char)(msg[0] - 'a' + 'A');
        tm_app_say(app, msg);
    }
    app->moving.rig_view = 0;
    app->pen.mode = TM_MODE_DRAW;
    frame_changed(app);
}

static void mark_toggle(tm_app_t *app)
{
    if (app->pen.mode == TM_MODE_MARK) {
        app->pen.mode = TM_MODE_DRAW;
    } else {
        app->pen.mode = TM_MODE_MARK;
        app->moving.rig_view = 0;
        if (!tm_anim_skeleton(&app->moving.anim, &app->doc, app->doc.cur))
            tm_anim_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
    }
    canvas_invalidate(app);
    dirty_add(app, app->layout.figure_box);
}

static void rig_now(tm_app_t *app, int view)
{
    tm_anim_status_t st = tm_anim_rig(&app->moving.anim, &app->doc);
    anim_report(app, st, TM_DOC_OK);
    app->moving.rig_view = st == TM_ANIM_OK && view;
    canvas_invalidate(app);
}

static void button_activate(tm_app_t *app, int id)
{
    tm_doc_t *d = &app->doc;
    if (!app->layout.buttons[id].enabled) {
        /* A full animation greys New/Copy frame; a tap on them still says
         * why (design §3: a full pool is told, never a silent drop). */
        if ((id == TM_BTN_ADD || id == TM_BTN_DUP) && !app->play.playing &&
            tm_doc_frame_count(d) >= TM_MAX_FRAMES)
            report(app, TM_DOC_FULL_FRAMES);
        return;
    }
    if (app->play.playing && id != TM_BTN_PLAY) return;
    switch ((tm_button_id_t)id) {
    case TM_BTN_PEN: app->pen.tool = TM_UI_TOOL_PEN; break;
    case TM_BTN_ERASER: app->pen.tool = TM_UI_TOOL_ERASER; break;
    case TM_BTN_UNDO:
        if (app->pen.mode == TM_MODE_MARK) { mark_untap(app); break; }
        report(app, tm_doc_undo(d));
        frame_changed(app);
        break;
    case TM_BTN_REDO: report(app, tm_doc_redo(d)); frame_changed(app); break;
    case TM_BTN_ONION: app->pen.onion = !app->pen.onion; canvas_invalidate(app); break;
    case TM_BTN_PLAY:
        if (app->play.playing) play_stop(app);
        else if (tm_doc_frame_count(d) > 1) {
            app->play.playing = 1;
            app->play.return_frame = d->cur;
            d->cur = 0;
            app->play.next_ms = app->now + 1000u / (uint32_t)d->fps;
            frame_changed(app);
        }
        break;
    case TM_BTN_SAVE: export_begin(app); break;
    case TM_BTN_SKELETON: mark_toggle(app); break;
    case TM_BTN_GUESS: skeleton_guess(app); break;
    case TM_BTN_HINT: hint_request(app, NULL); app->hint.show = 1; break;
    case TM_BTN_SHOWHINT: app->hint.show = !app->hint.show; canvas_invalidate(app); break;
    case TM_BTN_MOTION: tm_anim_next_label(&app->moving.anim); break;
    case TM_BTN_TRAVEL: app->moving.anim.travel = !app->moving.anim.travel; break;
    case TM_BTN_RIG:
        if (app->moving.rig_view) { app->moving.rig_view = 0; canvas_invalidate(app); }
        else { app->pen.mode = TM_MODE_DRAW; rig_now(app, 1); }
        break;
    case TM_BTN_FIXRIG:
        if (app->pen.mode == TM_MODE_FIXRIG) { app->pen.mode = TM_MODE_DRAW; app->moving.rig_view = 0; }
        else { rig_now(app, 1); if (app->moving.rig_view) app->pen.mode = TM_MODE_FIXRIG; }
        app->moving.fix_stroke = -1;
        canvas_invalidate(app);
        dirty_add(app, app->layout.figure_box);
        break;
    case TM_BTN_NEXTPOSE: anim_next(app, 1); break;
    case TM_BTN_FILL: anim_next(app, app->cfg.fill_frames ? app->cfg.fill_frames : 4); break;
    case TM_BTN_ADD: report(app, tm_doc_frame_add(d)); frame_changed(app); break;
    case TM_BTN_DUP: report(app, tm_doc_frame_duplicate(d)); frame_changed(app); break;
    case TM_BTN_DEL: report(app, tm_doc_frame_delete(d)); frame_changed(app); break;
    case TM_BTN_PREV: if (d->cur > 0) { tm_doc_frame_goto(d, d->cur - 1); frame_changed(app); } break;
    case TM_BTN_NEXT: tm_doc_frame_goto(d, d->cur + 1); frame_changed(app); break;
    case TM_BTN_COUNT: break;
    }
    buttons_invalidate(app);
}

static void key_action(tm_app_t *app, int key)
{
    static const int map[][2] = {
        { TM_KEY_UNDO, TM_BTN_UNDO }, { TM_KEY_REDO, TM_BTN_REDO }, { TM_KEY_NEXT_FRAME, TM_BTN_NEXT },
        { TM_KEY_PREV_FRAME, TM_BTN_PREV }, { TM_KEY_ADD_FRAME, TM_BTN_ADD }, { TM_KEY_DUP_FRAME, TM_BTN_DUP },
        { TM_KEY_DELETE_FRAME, TM_BTN_DEL }, { TM_KEY_PLAY, TM_BTN_PLAY }, { TM_KEY_ERASER, TM_BTN_ERASER },
        { TM_KEY_PEN, TM_BTN_PEN }, { TM_KEY_ONION, TM_BTN_ONION },
    };
    buttons_update(app);
    for (unsigned i = 0; i < sizeof map / sizeof map[0]; i++)
        if (map[i][0] == key) button_activate(app, map[i][1]);
    if (key == TM_KEY_SAVE) save_now(app);
    if (key == TM_KEY_ESCAPE && !app->cfg.kiosk) app->quit = 1;
}

/* ---- kiosk: the visitor leaves, the station invites the next one ----------- */
#define KIOSK_ARCHIVES ((int)(sizeof ((tm_app_t *)0)->kiosk.archives / sizeof ((tm_app_t *)0)->kiosk.archives[0]))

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
    if (app->cfg.idle_export && app->cfg.export_folder && !app->export.running) export_begin(app);
    if (!app->cfg.session_path) return;
    char dir[TM_PATH_MAX], path[TM_PATH_MAX + 64], err[400], stamp[32];
    archive_dir_of(app, dir, sizeof dir);
    mkdir(dir, 0750);
    time_t t = time(NULL);
    struct tm tmv;
    gmtime_r(&t, &tmv);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tmv);
    snprintf(path, sizeof path, "%s/visitor-%s-%u.tmsn", dir, stamp, (unsigned)app->now);
    skeletons_to_io(app);
    if (tm_session_save(path, &app->doc, &tm_fs_posix, &app->io, err, sizeof err) != TM_SESSION_OK) {
        tm_app_say(app, err);
        return;
    }
    app->kiosk.archive_head = (app->kiosk.archive_head + 1) % KIOSK_ARCHIVES;
    snprintf(app->kiosk.archives[app->kiosk.archive_head], sizeof app->kiosk.archives[0], "%s", path);
    if (app->kiosk.n_archives < KIOSK_ARCHIVES) app->kiosk.n_archives++;
}

static void attract_show(tm_app_t *app)
{
    tm_doc_clear(&app->doc);
    tm_anim_forget(&app->moving.anim);
    if (app->kiosk.n_archives) {
        int k = (app->kiosk.archive_head - app->kiosk.attract_pick % app->kiosk.n_archives + KIOSK_ARCHIVES) % KIOSK_ARCHIVES;
        char err[400];
        if (tm_session_load(app->kiosk.archives[k], &app->doc, &tm_fs_posix, &app->io, err, sizeof err) != TM_SESSION_OK)
            tm_doc_clear(&app->doc);
    }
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
    app->kiosk.attract = 1;
    app->kiosk.attract_pick = 0;
    app->pen.mode = TM_MODE_DRAW;
    app->moving.rig_view = 0;
    app->hint.show = app->hint.have = 0;
    attract_show(app);
}

/* The next visitor: a fresh, empty animation (the last one is kept). */
static void attract_end(tm_app_t *app)
{
    app->kiosk.attract = 0;
    app->play.playing = 0;
    tm_doc_clear(&app->doc);
    tm_doc_forget_history(&app->doc);
    tm_anim_forget(&app->moving.anim);
    if (app->hint.ready) tm_hint_reset(&app->hint.engine);
    app->pen.tool = TM_UI_TOOL_PEN;
    tm_app_say(app, "Welcome! Draw a character with the pen; the buttons help you animate it.");
    tm_app_invalidate(app);
}

static void kiosk_tick(tm_app_t *app)
{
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

/* ---- operator: a long press on the title (3 s) opens a small panel --------- */
static tm_rect_t operator_rect(const tm_app_t *app, int i)
{
    int w = (int)(260 * app->layout.ui), h = (int)(64 * app->layout.ui), gap = (int)(12 * app->layout.ui);
    int x = (app->layout.w - w) / 2, y0 = app->layout.h / 2 - 2 * (h + gap);
    return (tm_rect_t){ x, y0 + i * (h + gap), w, h };
}

static const char *const operator_labels[4] = { "Close", "Save now", "Next visitor", "Quit TraceMove" };

static void operator_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    if (!app->kiosk.operator_panel) return;
    tm_rect_t box = operator_rect(app, 0);
    box.x -= 20; box.y -= 70; box.w += 40; box.h = operator_rect(app, 3).y + operator_rect(app, 3).h + 20 - box.y;
    tm_render_round_rect(img, box, 14, 0x30343au, clip);
    tm_rect_t t = { box.x, box.y + 10, box.w, 50 };
    char line[160];
    snprintf(line, sizeof line, "Operator  \xc2\xb7  hints %s  \xc2\xb7  export %s", app->db_ok ? "on" : "off",
             app->cfg.export_folder ? app->cfg.export_folder : "off");
    tm_text_draw_wrapped(&app->text, TM_FONT_SMALL, line, t, 0xffffffu, img->px, img->stride, clip);
    for (int i = 0; i < 4; i++) {
        tm_rect_t r = operator_rect(app, i);
        tm_render_round_rect(img, r, 10, COL_BUTTON, clip);
        tm_text_draw_centred(&app->text, TM_FONT_LABEL, operator_labels[i], r, COL_TEXT, img->px, img->stride, clip);
    }
}

/* Returns 1 when the press belonged to the operator panel. */
static int operator_press(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->kiosk.operator_panel) return 0;
    for (int i = 0; i < 4; i++) {
        if (!tm_rect_contains(operator_rect(app, i), (int)ev->x, (int)ev->y)) continue;
        if (i == 1) save_now(app);
        if (i == 2) { app->kiosk.operator_panel = 0; attract_begin(app); attract_end(app); }
        if (i == 3) app->quit = 1;
        break;
    }
    app->kiosk.operator_panel = 0;
    tm_app_invalidate(app);
    return 1;
}

/* ---- pen ----------------------------------------------------------------------------------------- */
static tm_sample_t to_doc(const tm_app_t *app, const tm_event_t *ev)
{
    tm_sample_t s;
    s.x = (ev->x - app->layout.to_screen.ox) / app->layout.to_screen.scale;
    s.y = (ev->y - app->layout.to_screen.oy) / app->layout.to_screen.scale;
    s.p = ev->pressure < 0 ? 0 : ev->pressure > 1 ? 1 : ev->pressure;
    s.t = ev->time_ms;
    return s;
}

static void dirty_segment(tm_app_t *app, tm_sample_t a, tm_sample_t b, float width)
{
    float bb[4] = { fminf(a.x, b.x), fminf(a.y, b.y), fmaxf(a.x, b.x), fmaxf(a.y, b.y) };
    int pad = (int)ceilf(width * 0.5f * app->layout.to_screen.scale) + 2;
    dirty_add(app, tm_rect_intersect(tm_render_doc_rect(bb, app->layout.to_screen, pad), app->layout.canvas));
}

static void ring_update(tm_app_t *app, const tm_event_t *ev, int show)
{
    if (!tm_rect_empty(app->pen.ring_drawn)) dirty_add(app, app->pen.ring_drawn);
    app->pen.hover_valid = show && tm_rect_contains(app->layout.canvas, (int)ev->x, (int)ev->y);
    app->pen.hover_x = ev->x;
    app->pen.hover_y = ev->y;
    if (app->pen.hover_valid && app->pen.tool == TM_UI_TOOL_ERASER) {
        int rr = (int)ceilf(TM_ERASER_RADIUS * app->layout.to_screen.scale) + 3;
        app->pen.ring_drawn = (tm_rect_t){ (int)ev->x - rr, (int)ev->y - rr, 2 * rr, 2 * rr };
        dirty_add(app, app->pen.ring_drawn);
    } else {
        app->pen.ring_drawn = (tm_rect_t){ 0, 0, 0, 0 };
    }
}

static void erase_at(tm_app_t *app, tm_sample_t s)
{
    float bb[4];
    tm_doc_status_t st;
    if (tm_doc_erase_at(&app->doc, s.x, s.y, TM_ERASER_RADIUS, bb, &st)) {
        canvas_dirty_doc(app, bb);
        strip_invalidate(app);
    }
    report(app, st);
}

static int hit_button(const tm_app_t *app, float x, float y)
{
    for (int i = 0; i < TM_BTN_COUNT; i++)
        if (tm_rect_contains(app->layout.buttons[i].r, (int)x, (int)y)) return i;
    return -1;
}

static int hit_strip(const tm_app_t *app, float x, float y)
{
    int slots = strip_slots(app);
    for (int s = 0; s < slots; s++) {
        tm_rect_t c = strip_cell(app, s);
        tm_rect_t grow = { c.x - 5, c.y - 8, c.w + 10, c.h + 16 };
        if (tm_rect_contains(grow, (int)x, (int)y)) {
            int index = app->layout.strip_first + s;
            return index < (int)tm_doc_frame_count(&app->doc) ? index : -1;
        }
    }
    return -1;
}

static void pen_down(tm_app_t *app, const tm_event_t *ev)
{
    app->pen.down = 1;
    app->pen.last = *ev;
    if (app->kiosk.attract) { attract_end(app); app->pen.press = TM_PRESS_NONE; return; }
    if (operator_press(app, ev)) { app->pen.press = TM_PRESS_NONE; return; }
    if (tm_rect_contains(app->layout.title, (int)ev->x, (int)ev->y) && ev->x < app->layout.canvas.x) {
        app->kiosk.title_down_ms = app->now ? app->now : 1;
        app->pen.press = TM_PRESS_TITLE;
        return;
    }
    int b = hit_button(app, ev->x, ev->y);
    if (b >= 0) {
        app->pen.press = TM_PRESS_BUTTON;
        app->pen.press_button = b;
        app->layout.buttons[b].pressed = 1;
        dirty_add(app, app->layout.buttons[b].r);
        return;
    }
    int f = hit_strip(app, ev->x, ev->y);
    if (f >= 0 && !app->play.playing) {
        app->pen.press = TM_PRESS_STRIP;
        tm_doc_frame_goto(&app->doc, (uint32_t)f);
        frame_changed(app);
        return;
    }
    if (!tm_rect_contains(app->layout.canvas, (int)ev->x, (int)ev->y)) { app->pen.press = TM_PRESS_NONE; return; }
    if (app->play.playing) { play_stop(app); app->pen.press = TM_PRESS_NONE; return; }
    tm_sample_t s = to_doc(app, ev);
    if (app->pen.mode == TM_MODE_MARK) { app->pen.press = TM_PRESS_MARK; mark_press(app, s); return; }
    if (app->pen.mode == TM_MODE_FIXRIG) { app->pen.press = TM_PRESS_NONE; fixrig_press(app, s); return; }
    int erasing = ev->tool == TM_DEVICE_TOOL_ERASER || app->pen.tool == TM_UI_TOOL_ERASER;
    if (erasing) {
        app->pen.press = TM_PRESS_ERASE;
        tm_doc_erase_begin(&app->doc);
        erase_at(app, s);
        return;
    }
    tm_doc_status_t st = tm_doc_draw_begin(&app->doc, s, TM_INK_WIDTH);
    if (st != TM_DOC_OK) { report(app, st); app->pen.press = TM_PRESS_NONE; return; }
    app->pen.press = TM_PRESS_DRAW;
    dirty_segment(app, s, s, TM_INK_WIDTH);
}

static void pen_move(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->pen.down) return;
    tm_sample_t s = to_doc(app, ev);
    switch (app->pen.press) {
    case TM_PRESS_DRAW: {
        uint32_t n;
        const tm_sample_t *p = tm_doc_draw_samples(&app->doc, &n);
        tm_sample_t last = n ? p[n - 1] : s;
        int added;
        tm_doc_status_t st = tm_doc_draw_add(&app->doc, s, &added);
        if (st != TM_DOC_OK) {
            /* The pool filled: the stroke so far was kept; stop here. */
            report(app, st);
            app->pen.press = TM_PRESS_NONE;
            canvas_invalidate(app);
            strip_invalidate(app);
            break;
        }
        if (added || s.p > last.p) dirty_segment(app, last, s, TM_INK_WIDTH);
        break;
    }
    case TM_PRESS_ERASE:
        erase_at(app, s);
        ring_update(app, ev, 1);
        break;
    case TM_PRESS_MARK: mark_drag(app, s); break;
    case TM_PRESS_BUTTON: {
        int inside = tm_rect_contains(app->layout.buttons[app->pen.press_button].r, (int)ev->x, (int)ev->y);
        if (inside != app->layout.buttons[app->pen.press_button].pressed) {
            app->layout.buttons[app->pen.press_button].pressed = (uint8_t)inside;
            dirty_add(app, app->layout.buttons[app->pen.press_button].r);
        }
        break;
    }
    default: break;
    }
    app->pen.last = *ev;
}

static void pen_up(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->pen.down) return;
    app->pen.down = 0;
    switch (app->pen.press) {
    case TM_PRESS_DRAW: {
        tm_stroke_id_t id;
        tm_doc_status_t st = tm_doc_draw_end(&app->doc, &id);
        report(app, st);
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, id);
        if (s) {
            /* Blend just the new stroke into the cache: it is on top. */
            tm_image_t img = cache_image(app);
            tm_rect_t all = { 0, 0, img.w, img.h };
            tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(&app->doc, s), s->n_samples,
                             s->width, app->layout.to_cache, all, COL_INK, 255);
            tm_rect_t r = tm_render_doc_rect(s->bbox, app->layout.to_screen, 2);
            dirty_add(app, tm_rect_intersect(r, app->layout.canvas));
            if (app->cfg.hint_live || app->hint.have) hint_request(app, s->bbox);
        } else {
            canvas_invalidate(app);
        }
        strip_invalidate(app);
        break;
    }
    case TM_PRESS_ERASE:
        tm_doc_erase_end(&app->doc);
        if (app->cfg.hint_live || app->hint.have) hint_request(app, NULL);
        break;
    case TM_PRESS_MARK:
        app->moving.drag_joint = -1;
        dirty_add(app, app->layout.canvas);
        break;
    case TM_PRESS_TITLE:
        /* the hidden operator gesture: hold the title for three seconds */
        if (app->now - app->kiosk.title_down_ms >= 3000u) { app->kiosk.operator_panel = 1; tm_app_invalidate(app); }
        break;
    case TM_PRESS_BUTTON: {
        tm_button_t *b = &app->layout.buttons[app->pen.press_button];
        int inside = tm_rect_contains(b->r, (int)ev->x, (int)ev->y) && !(ev->flags & TM_EVF_CANCELLED);
        b->pressed = 0;
        dirty_add(app, b->r);
        if (inside) button_activate(app, app->pen.press_button);
        break;
    }
    default: break;
    }
    app->pen.press = TM_PRESS_NONE;
}

void tm_app_event(tm_app_t *app, const tm_event_t *ev)
{
    if (ev->type == TM_EV_PEN_DOWN || ev->type == TM_EV_PEN_MOVE || ev->type == TM_EV_KEY)
        app->kiosk.last_input_ms = app->now;
    switch (ev->type) {
    case TM_EV_PEN_DOWN: pen_down(app, ev); break;
    case TM_EV_PEN_MOVE: pen_move(app, ev); break;
    case TM_EV_PEN_UP: pen_up(app, ev); ring_update(app, ev, 0); break;
    case TM_EV_HOVER: if (!app->pen.down) ring_update(app, ev, ev->tool == TM_DEVICE_TOOL_ERASER || app->pen.tool == TM_UI_TOOL_ERASER); break;
    case TM_EV_KEY: if (!app->pen.down) key_action(app, ev->key); break;
    case TM_EV_RESIZE: tm_app_resize(app, ev->size.width, ev->size.height); break;
    case TM_EV_QUIT: app->quit = 1; break;
    case TM_EV_DEVICE:
        tm_app_say(app, ev->flags & TM_EVF_ADDED ? "The pen is connected." : "The pen was disconnected; what you drew is kept.");
        break;
    default: break;
    }
}

void tm_app_tick(tm_app_t *app, uint32_t now_ms)
{
    app->now = now_ms;
    tm_doc_t *d = &app->doc;
    if (app->play.playing && (int32_t)(now_ms - app->play.next_ms) >= 0) {
        d->cur = (d->cur + 1) % d->n_frames;
        app->play.next_ms += 1000u / (uint32_t)d->fps;
        if ((int32_t)(now_ms - app->play.next_ms) > 1000) app->play.next_ms = now_ms;
        frame_changed(app);
    }
    export_check(app);
    hint_work(app);
    if (!app->kiosk.last_input_ms) app->kiosk.last_input_ms = now_ms;
    kiosk_tick(app);
    if (app->msg.text[0] && app->msg.until == 0) app->msg.until = now_ms + 8000u;
    if (app->msg.text[0] && (int32_t)(now_ms - app->msg.until) >= 0) {
        app->msg.text[0] = 0;
        dirty_add(app, app->layout.message_bar);
    }
    if (d->changes != app->save.last_seen_changes) {
        app->save.last_seen_changes = d->changes;
        app->save.last_change_ms = now_ms;
    }
    if (app->cfg.autosave && d->changes != app->save.saved_changes && !d->drawing && !d->change_open &&
        now_ms - app->save.last_change_ms >= TM_AUTOSAVE_MS)
        save_now(app);
}

/* ---- start-up ---------------------------------------------------------------------------------------- */
int tm_app_init(tm_app_t *app, const tm_app_config_t *cfg, char *err, size_t errlen)
{
    memset(app, 0, offsetof(tm_app_t, px));
    app->cfg = *cfg;
    err[0] = 0;
    tm_doc_init(&app->doc);
    app->pen.onion = TM_ONION_DEFAULT;
    app->pen.tool = TM_UI_TOOL_PEN;
    char terr[256];
    int scale = (int)(20.0f * (cfg->height > 0 ? (float)cfg->height / 800.0f : 1.0f));
    if (scale < 12) scale = 12;
    if (scale > 30) scale = 30;
    if (tm_text_init(&app->text, cfg->font_path ? cfg->font_path : TM_FONT_PATH,
                     cfg->font_bold_path ? cfg->font_bold_path : TM_FONT_BOLD_PATH, scale, terr, sizeof terr) != 0)
        snprintf(err, errlen, "%s", terr);
    app->moving.drag_joint = -1;
    app->moving.fix_stroke = -1;
    if (cfg->db_path) {
        tm_db_err_t de = tm_db_open(&app->db, cfg->db_path, NULL);
        app->db_ok = de == TM_DB_OK;
        if (!app->db_ok) {
            /* the station runs on without hints; the message names the file */
            snprintf(err, errlen, "%s", tm_db_message(&app->db));
        }
    }
    tm_anim_init(&app->moving.anim, app->db_ok ? &app->db : NULL);
    if (app->db_ok) app->hint.ready = tm_hint_init(&app->hint.engine, &app->db, NULL) == TM_HINT_OK;
    tm_app_resize(app, cfg->width, cfg->height);
    if (err[0]) tm_app_say(app, err);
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
    skeletons_from_io(app);
    app->save.saved_changes = app->save.last_seen_changes = app->doc.changes;
    tm_app_invalidate(app);
    return 0;
}
