/* hint_ui.c — the static pose hint's interface (design §8): an update is
 * queued when the frame changes, the engine runs one slice per display
 * frame, and the finished hint shows as a faint shadow under the strokes
 * and in a small side window (drawn in compose.c). */
#include "app_internal.h"

#include <string.h>

/* The shadow under the strokes: the hint image (300×300) sampled
 * bilinearly at canvas resolution, faint (blend alpha for the tint). */
void app_hint_shadow(tm_app_t *app, uint8_t *out, int side)
{
    const uint8_t *h = app->hint.px;
    float k = (float)TM_STATIC_HINT_SIZE / (float)side;
    for (int y = 0; y < side; y++) {
        float fy = ((float)y + 0.5f) * k - 0.5f;
        int y0 = (int)fy;
        float wy = fy - (float)y0;
        if (y0 < 0) { y0 = 0; wy = 0; }
        int y1 = y0 + 1 < TM_STATIC_HINT_SIZE ? y0 + 1 : y0;
        uint8_t *row = out + (size_t)y * (size_t)side;
        for (int x = 0; x < side; x++) {
            float fx = ((float)x + 0.5f) * k - 0.5f;
            int x0 = (int)fx;
            float wx = fx - (float)x0;
            if (x0 < 0) { x0 = 0; wx = 0; }
            int x1 = x0 + 1 < TM_STATIC_HINT_SIZE ? x0 + 1 : x0;
            float v = (1 - wy) * ((1 - wx) * h[y0 * TM_STATIC_HINT_SIZE + x0] + wx * h[y0 * TM_STATIC_HINT_SIZE + x1]) +
                      wy * ((1 - wx) * h[y1 * TM_STATIC_HINT_SIZE + x0] + wx * h[y1 * TM_STATIC_HINT_SIZE + x1]);
            row[x] = (uint8_t)(unsigned)(v * 0.55f);   /* faint: the visitor's strokes stay on top */
        }
    }
}

/* Queues a hint update for the current frame: the query image is drawn
 * again where the frame changed, and the engine works on it in slices. */
void app_hint_request(tm_app_t *app, const float *bbox)
{
    if (!app->hint.ready) return;
    const tm_frame_t *f = tm_doc_frame_at(&app->doc, app->doc.cur);
    tm_box_t dirty;
    if (bbox && app->hint.frame == app->doc.order[app->doc.cur]) {
        dirty = tm_static_hint_rect_from_doc(bbox);
        tm_static_hint_render_query_rect(&app->doc, f, dirty, app->hint.query);
    } else {
        tm_static_hint_render_query(&app->doc, f, app->hint.query);
        dirty = (tm_box_t){ 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE };
    }
    app->hint.frame = app->doc.order[app->doc.cur];
    app->hint.frame_version = f->version;
    tm_static_hint_begin_update(&app->hint.engine, app->hint.query, dirty);
    app->hint.wanted = 1;
}

/* One slice of hint work per display frame (design §8). */
void app_hint_work(tm_app_t *app)
{
    if (!app->hint.wanted) return;
    if (!tm_static_hint_step(&app->hint.engine, TM_STATIC_HINT_SLICE_UNITS)) return;
    app->hint.wanted = 0;
    const uint8_t *img = tm_static_hint_image(&app->hint.engine);
    if (img) memcpy(app->hint.px, img, sizeof app->hint.px);
    else memset(app->hint.px, 0, sizeof app->hint.px);
    app->hint.have = img != NULL;
    app_shadow_stale(app);
    /* said only about a drawing: an empty frame simply has no shadow */
    if (!img && tm_doc_frame_at(&app->doc, app->doc.cur)->n)
        tm_app_say(app, "No figure in the database looks like this drawing yet; draw a little more.");
    app_canvas_invalidate(app);
    app_dirty_add(app, app->layout.hint_box);
}
