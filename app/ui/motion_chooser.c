/* motion_chooser.c — the Motion chooser: a panel over the canvas with one
 * tile per motion the database holds, each with a name a visitor
 * understands and a small stick figure doing the motion, so a visitor can
 * choose without reading.  Tapping a tile chooses that motion; tapping
 * anywhere else closes the panel.
 *
 * The preview of a motion is its first unmirrored clip (any clip when all
 * are mirrored), root-centred, looped at the clip's frame rate, seen from
 * the front unless another view shows clearly more of the motion (a walk's
 * legs swing across the side view: 1.5 times the front's joint variance or
 * more picks the view with the most).  While the panel is open only the previews are redrawn, at most
 * TM_CHOOSER_FPS times a second.  Limits: TM_ANIMATE_MAX_LABELS tiles.
 * Depends on motion/animate.h (the clips and labels), draw/, app_internal.h. */
#include "app_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define TM_CHOOSER_FPS 12u

/* Names for the motion labels the shared libraries use; any other label is
 * shown with its dashes as spaces and a capital first letter. */
static const struct { const char *label, *name; } motion_names[] = {
    { "walk", "Walk" },                  { "walk-back", "Walk backwards" },
    { "walk-left", "Walk to the left" }, { "walk-right", "Walk to the right" },
    { "walk-uneven", "Walk on rough ground" },
    { "run", "Run" },                    { "dash", "Sprint" },
    { "jump", "Jump" },                  { "hop", "Hop" },
    { "jumping-jacks", "Jumping jacks" },{ "bow", "Bow" },
    { "bye", "Wave goodbye" },           { "byebye", "Wave bye-bye" },
    { "wave-hello", "Wave hello" },      { "guide", "Show the way" },
    { "call", "Call someone over" },     { "respond", "Answer a call" },
    { "kick", "Kick" },                  { "punch", "Punch" },
    { "boxing", "Box" },                 { "slash", "Slash" },
    { "swordplay", "Sword fight" },      { "dance", "Dance" },
    { "dab", "Dab" },                    { "zombie", "Zombie walk" },
    { "dribble", "Dribble a ball" },     { "climb", "Climb" },
    { "scoop", "Scoop" },                { "wash", "Wash" },
};

void app_motion_name(const char *label, char *out, size_t size)
{
    for (size_t i = 0; i < sizeof motion_names / sizeof motion_names[0]; i++)
        if (!strcmp(motion_names[i].label, label)) { snprintf(out, size, "%s", motion_names[i].name); return; }
    snprintf(out, size, "%s", label);
    for (char *p = out; *p; p++)
        if (*p == '-' || *p == '_') *p = ' ';
    out[0] = (char)toupper((unsigned char)out[0]);
}

/* ---- which clip and view a tile previews ------------------------------------- */

/* Summed variance of the root-centred joints over the clip in view v. */
static float view_motion(const tm_motion_ref_t *c, int v)
{
    double var = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        for (int k = 0; k < 2; k++) {
            double m = 0, m2 = 0;
            for (int f = 0; f < c->n_frames; f++) {
                double x = tm_motion_ref_joints(c, f, v)[j * 2 + k];
                m += x; m2 += x * x;
            }
            m /= c->n_frames;
            var += m2 / c->n_frames - m * m;
        }
    return (float)var;
}

/* Picks each tile's clip and view, once at start-up (tm_app_init): the
 * variance pass reads every frame of every view, too much for a tap. */
void app_chooser_prepare(tm_app_t *app)
{
    tm_animate_t *a = &app->moving.anim;
    tm_app_chooser_t *ch = &app->moving.chooser;
    for (int l = 0; l < a->n_labels; l++) {
        int best = -1;
        for (int c = 0; c < a->set.n_clips; c++) {
            if (strcmp(a->clips[c].label, a->labels[l])) continue;
            if (best < 0 || (a->clips[best].mirrored && !a->clips[c].mirrored)) best = c;
        }
        ch->clip[l] = best;
        ch->view[l] = 0;
        if (best < 0) continue;
        float most = -1, front = -1;
        int front_view = -1;
        for (int v = 0; v < a->clips[best].n_views; v++) {
            float m = view_motion(&a->clips[best], v);
            if (m > most) { most = m; ch->view[l] = v; }
            float yaw = a->clips[best].yaw_deg ? a->clips[best].yaw_deg[v] : 0.0f;
            if (fabsf(yaw) < 1.0f || fabsf(yaw - 360.0f) < 1.0f) { front = m; front_view = v; }
        }
        if (front_view >= 0 && front * 1.5f >= most) ch->view[l] = front_view;
    }
}

/* ---- layout -------------------------------------------------------------------- */

/* Tiles in a grid over the canvas: as square as the count allows. */
tm_rect_t app_chooser_tile(const tm_app_t *app, int i)
{
    int n = app->moving.anim.n_labels;
    tm_rect_t c = app->layout.canvas;
    int cols = 1;
    while (cols * cols < n) cols++;
    int rows = (n + cols - 1) / cols;
    int pad = (int)(10 * app->layout.ui);
    int head = (int)(56 * app->layout.ui);
    int tw = (c.w - pad * (cols + 1)) / cols, th = (c.h - head - pad * (rows + 1)) / rows;
    return (tm_rect_t){ c.x + pad + (i % cols) * (tw + pad), c.y + head + pad + (i / cols) * (th + pad), tw, th };
}

/* The part of a tile the figure moves in (above its name). */
static tm_rect_t tile_figure(const tm_app_t *app, tm_rect_t t)
{
    int name_h = (int)(34 * app->layout.ui);
    return (tm_rect_t){ t.x + 4, t.y + 4, t.w - 8, t.h - name_h - 8 };
}

void app_chooser_open(tm_app_t *app)
{
    if (app->moving.anim.n_labels < 1) return;
    app->moving.chooser.open = 1;
    app->moving.chooser.t0 = app->now;
    app->moving.chooser.shown = 0;
    app_dirty_add(app, app->layout.canvas);
}

static void chooser_close(tm_app_t *app)
{
    app->moving.chooser.open = 0;
    app_canvas_invalidate(app);
    app_buttons_invalidate(app);
}

int app_chooser_press(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->moving.chooser.open) return 0;
    for (int i = 0; i < app->moving.anim.n_labels; i++)
        if (tm_rect_contains(app_chooser_tile(app, i), (int)ev->x, (int)ev->y)) {
            app->moving.anim.label = i;
            char name[64], line[128];
            app_motion_name(app->moving.anim.labels[i], name, sizeof name);
            snprintf(line, sizeof line, "Motion: %s. Next frame or Fill 4 follows it.", name);
            tm_app_say(app, line);
            break;
        }
    chooser_close(app);
    return 1;
}

/* The preview frame of tile i at the current time. */
static int preview_frame(const tm_app_t *app, int i)
{
    const tm_animate_t *a = &app->moving.anim;
    int c = app->moving.chooser.clip[i];
    if (c < 0) return 0;
    float fps = a->clips[c].fps > 0 ? a->clips[c].fps : 12.0f;
    uint32_t ms = app->now - app->moving.chooser.t0;
    return (int)((float)ms * fps / 1000.0f) % a->clips[c].n_frames;
}

void app_chooser_tick(tm_app_t *app)
{
    tm_app_chooser_t *ch = &app->moving.chooser;
    if (!ch->open) return;
    uint32_t step = (app->now - ch->t0) * TM_CHOOSER_FPS / 1000u;
    if (ch->shown && step == ch->step) return;
    ch->step = step;
    ch->shown = 1;
    for (int i = 0; i < app->moving.anim.n_labels; i++)
        app_dirty_add(app, tile_figure(app, app_chooser_tile(app, i)));
}

/* ---- drawing ------------------------------------------------------------------- */

static void figure_draw(tm_app_t *app, tm_image_t *img, tm_rect_t box, int i, tm_rect_t clip)
{
    const tm_animate_t *a = &app->moving.anim;
    int c = app->moving.chooser.clip[i];
    if (c < 0) return;
    const tm_motion_ref_t *ref = &a->clips[c];
    const float *p = tm_motion_ref_joints(ref, preview_frame(app, i), app->moving.chooser.view[i]);
    float h = ref->height > 0.1f ? ref->height : 1.7f;
    /* the root sits a little below the middle; 1.25 heights fill the box
     * so raised arms and jumps stay inside */
    float s = (float)box.h / (1.25f * h);
    tm_xform_t xf = { s, box.x + box.w * 0.5f, box.y + box.h * 0.52f };
    tm_rect_t cl = tm_rect_intersect(box, clip);
    if (tm_rect_empty(cl)) return;
    float w = 3.0f * app->layout.ui / s;
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int j = tm_skeleton_bones[b].child, q = tm_skeleton_bones[b].parent;
        tm_sample_t seg[2] = { { p[q * 2], p[q * 2 + 1], 1, 0 }, { p[j * 2], p[j * 2 + 1], 1, 0 } };
        tm_render_stroke(img, app->px.mask, seg, 2, w, xf, cl, COL_INK, 255);
    }
    /* the head: a ring around the head joint, a sixth of the height */
    float r = h / 12.0f;
    tm_sample_t ring[25];
    for (int k = 0; k <= 24; k++) {
        float t = (float)k * 6.2831853f / 24.0f;
        ring[k] = (tm_sample_t){ p[TM_JOINT_HEAD * 2] + r * cosf(t), p[TM_JOINT_HEAD * 2 + 1] - r * 0.6f + r * sinf(t), 1, 0 };
    }
    tm_render_stroke(img, app->px.mask, ring, 25, w, xf, cl, COL_INK, 255);
}

void app_chooser_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    if (!app->moving.chooser.open) return;
    tm_rect_t c = app->layout.canvas;
    tm_rect_t cc = tm_rect_intersect(c, clip);
    if (tm_rect_empty(cc)) return;
    tm_render_fill(img, cc, COL_BG);
    tm_rect_t head = { c.x, c.y, c.w, (int)(56 * app->layout.ui) };
    tm_text_draw_centred(&app->text, TM_FONT_TITLE, "Choose a motion", head, COL_TEXT, img->px, img->stride, cc);
    for (int i = 0; i < app->moving.anim.n_labels; i++) {
        tm_rect_t t = app_chooser_tile(app, i);
        if (tm_rect_empty(tm_rect_intersect(t, cc))) continue;
        int current = i == app->moving.anim.label;
        tm_render_round_rect(img, t, 10, current ? COL_BUTTON_DOWN : COL_PAPER, cc);
        tm_render_frame_rect(img, t, current ? 3 : 1, current ? COL_BUTTON_ON : COL_BORDER, cc);
        figure_draw(app, img, tile_figure(app, t), i, cc);
        char name[64];
        app_motion_name(app->moving.anim.labels[i], name, sizeof name);
        int name_h = (int)(34 * app->layout.ui);
        tm_rect_t nb = { t.x + 4, t.y + t.h - name_h - 4, t.w - 8, name_h };
        /* the prompt size a visitor reads from arm's length, smaller only
         * for a name too long for its tile */
        int font = tm_text_width(&app->text, TM_FONT_PROMPT, name) <= nb.w ? TM_FONT_PROMPT : TM_FONT_SMALL;
        tm_text_draw_centred(&app->text, font, name, nb, COL_TEXT, img->px, img->stride, cc);
    }
}
