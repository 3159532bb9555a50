/* skeleton_ui.c — the moving hint's interface (design §1): marking the
 * skeleton joint by joint, Guess skeleton, the Rig view and fixing a
 * stroke's bone, and the next frames the motion data suggests; and the
 * overlays compose.c calls for them (the skeleton on the canvas, the
 * figure naming the next joint).
 * Marking is sized for a pen (tm_config.h, px at 1280×800 scaled with the
 * screen): a press within TM_MARK_TOUCH_PX of a placed joint grabs it; a
 * drag carries the joint TM_MARK_LIFT_PX above the tip, in sight, with a
 * line down to the tip; every tap, drag and guess is one undo step on the
 * document's stack (tm_doc_note_push), so Undo and Redo take skeleton
 * edits back in turn with strokes and frames. */
#include "app_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The next joint to tap while marking (−1: all are placed). */
int app_next_joint(const tm_app_t *app)
{
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton((tm_animate_t *)&app->moving.anim, &app->doc, app->doc.cur);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        int j = tm_skeleton_tap_order[k];
        if (!sk || !sk->placed[j]) return j;
    }
    return -1;
}

/* ---- marking: taps and drags, each one undo step ---------------------------- */
/* Screen px at 1280×800, scaled with the screen, in document units. */
static float px_doc(const tm_app_t *app, float px)
{
    return px * app->layout.ui / app->layout.to_screen.scale;
}

/* The undo hook: exchanges a saved skeleton with frame frame_index's
 * (tm_doc_note_hook; undo and redo alike). */
void app_skeleton_note_swap(void *ctx, uint32_t frame_index, void *bytes, uint32_t n)
{
    tm_app_t *app = ctx;
    tm_app_skel_note_t *saved = bytes, now;
    if (n != sizeof *saved) return;
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, frame_index);
    if (!sk) sk = tm_animate_skeleton_new(&app->moving.anim, &app->doc, frame_index);
    if (!sk) return;
    now.skel = *sk;
    memcpy(now.guessed, app->moving.guessed, sizeof now.guessed);
    *sk = saved->skel;
    if (frame_index == app->doc.cur) memcpy(app->moving.guessed, saved->guessed, sizeof now.guessed);
    *saved = now;
    tm_animate_skeleton_edited(&app->moving.anim, &app->doc, frame_index);
    app->moving.drag_joint = -1;
    app_canvas_invalidate(app);
    app_dirty_add(app, app->layout.figure_box);
}

/* The current frame's skeleton and flags, for an undo step. */
static void note_take(tm_app_t *app, tm_app_skel_note_t *n)
{
    memset(n, 0, sizeof *n);
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (sk) n->skel = *sk;
    memcpy(n->guessed, app->moving.guessed, sizeof n->guessed);
}

/* One undo step holding *before, when the skeleton is no longer that. */
static void note_push_if_changed(tm_app_t *app, const tm_app_skel_note_t *before)
{
    tm_app_skel_note_t now;
    note_take(app, &now);
    if (!memcmp(&now, before, sizeof now)) return;
    tm_doc_status_t st = tm_doc_note_push(&app->doc, app->doc.cur, before, sizeof *before);
    if (st != TM_DOC_OK) app_report(app, st);
    app_buttons_invalidate(app);
}

/* A press while marking: grab the nearest joint within the touch radius,
 * or place the next one under the pen tip. */
void app_mark_press(tm_app_t *app, tm_sample_t s)
{
    note_take(app, &app->moving.before);
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) {
        sk = tm_animate_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
        memset(app->moving.guessed, 0, sizeof app->moving.guessed);
    }
    if (!sk) return;
    app->moving.press_at[0] = app->moving.pen_at[0] = s.x;
    app->moving.press_at[1] = app->moving.pen_at[1] = s.y;
    app->moving.lifted = 0;
    /* While joints are left to place, every press places the next one (in
     * a side view both shoulders sit on the neck, both hips on the
     * pelvis: grabbing the nearest would make them impossible to place);
     * once all are placed, a press grabs the nearest joint to move it. */
    float best = app_next_joint(app) >= 0 ? 0.0f : px_doc(app, TM_MARK_TOUCH_PX);
    app->moving.drag_joint = -1;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!sk->placed[j]) continue;
        float d = hypotf(sk->joints[j][0] - s.x, sk->joints[j][1] - s.y);
        if (d < best) { best = d; app->moving.drag_joint = j; }
    }
    if (app->moving.drag_joint < 0) {
        /* a tap places the joint where the pen touched */
        int j = app_next_joint(app);
        if (j < 0) return;
        sk->placed[j] = 1;
        app->moving.drag_joint = j;
        sk->joints[j][0] = s.x;
        sk->joints[j][1] = s.y;
        tm_animate_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
        app_dirty_add(app, app->layout.figure_box);
    }
    /* a grabbed joint stays put until the pen moves */
    app->doc.changes++;   /* skeletons are saved with the session */
    app_dirty_add(app, app->layout.canvas);
}

/* A drag: past the slop the joint leaves the pen tip and follows it
 * TM_MARK_LIFT_PX above, where the tip and the hand do not hide it; the
 * release leaves it there. */
void app_mark_drag(tm_app_t *app, tm_sample_t s)
{
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk || app->moving.drag_joint < 0) return;
    app->moving.pen_at[0] = s.x;
    app->moving.pen_at[1] = s.y;
    if (!app->moving.lifted &&
        hypotf(s.x - app->moving.press_at[0], s.y - app->moving.press_at[1]) < px_doc(app, TM_MARK_SLOP_PX))
        return;
    app->moving.lifted = 1;
    float x = s.x, y = s.y - px_doc(app, TM_MARK_LIFT_PX);
    sk->joints[app->moving.drag_joint][0] = x < 0 ? 0 : x > TM_DOC_SIZE ? TM_DOC_SIZE : x;
    sk->joints[app->moving.drag_joint][1] = y < 0 ? 0 : y > TM_DOC_SIZE ? TM_DOC_SIZE : y;
    app->moving.guessed[app->moving.drag_joint] = 0;
    tm_animate_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
    app->doc.changes++;
    app_dirty_add(app, app->layout.canvas);
}

/* The pen lifted: the press is one undo step if it changed anything. */
void app_mark_release(tm_app_t *app)
{
    note_push_if_changed(app, &app->moving.before);
    app->moving.drag_joint = -1;
    app->moving.lifted = 0;
    app_dirty_add(app, app->layout.canvas);
}

/* A ring of radius r px (screen) round document point p. */
static void ring_draw(tm_app_t *app, tm_image_t *img, const float p[2], float r, float w, uint32_t col,
                      tm_rect_t clip)
{
    tm_sample_t ring[33];
    float rd = r / app->layout.to_screen.scale;
    for (int k = 0; k <= 32; k++) {
        float a = (float)k * 6.2831853f / 32.0f;
        ring[k] = (tm_sample_t){ p[0] + rd * cosf(a), p[1] + rd * sinf(a), 1, 0 };
    }
    tm_render_stroke(img, app->px.mask, ring, 33, w, app->layout.to_screen, clip, col, 230);
}

/* The current frame's skeleton over the drawing, while marking, fixing
 * the rig or looking at it.  Joints are TM_MARK_JOINT_PX dots; one the
 * guess placed from the prior is orange and larger until it is moved; the
 * joint being dragged is red, ringed, with a line down to the pen tip. */
void app_skeleton_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    if (app->pen.mode == TM_MODE_DRAW && !app->moving.rig_view) return;
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    float u = app->layout.ui, sc = app->layout.to_screen.scale;
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int j = tm_skeleton_bones[b].child, p = tm_skeleton_bones[b].parent;
        if (!sk->placed[j] || !sk->placed[p]) continue;
        tm_sample_t seg[2] = { { sk->joints[p][0], sk->joints[p][1], 1, 0 }, { sk->joints[j][0], sk->joints[j][1], 1, 0 } };
        tm_render_stroke(img, app->px.mask, seg, 2, 3.0f * u / sc, app->layout.to_screen, clip, app_bone_colour(b), 170);
    }
    int dj = app->moving.drag_joint;
    if (dj >= 0 && app->moving.lifted && sk->placed[dj]) {
        tm_sample_t seg[2] = { { app->moving.pen_at[0], app->moving.pen_at[1], 1, 0 }, { sk->joints[dj][0], sk->joints[dj][1], 1, 0 } };
        tm_render_stroke(img, app->px.mask, seg, 2, 1.5f * u / sc, app->layout.to_screen, clip, 0xd0452fu, 200);
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!sk->placed[j]) continue;
        tm_sample_t dot = { sk->joints[j][0], sk->joints[j][1], 1, 0 };
        uint32_t col = j == dj ? 0xd0452fu : app->moving.guessed[j] ? 0xe8952au : 0x2f5f96u;
        float d = (app->moving.guessed[j] ? 1.3f : 1.0f) * TM_MARK_JOINT_PX * u / sc;
        tm_render_stroke(img, app->px.mask, &dot, 1, d, app->layout.to_screen, clip, col, 220);
    }
    if (dj >= 0 && sk->placed[dj]) ring_draw(app, img, sk->joints[dj], 0.5f * TM_MARK_JOINT_PX * u + 5.0f * u, 2.0f * u / sc, 0xd0452fu, clip);
}

/* The next joint to tap, for marking: its name in the prompt font (22 px
 * at 1280×800), and a small standing figure with that joint lit. */
void app_joint_figure_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t box = app->layout.figure_box;
    if (tm_rect_empty(tm_rect_intersect(box, clip)) || box.h < 60) return;
    if (app->pen.mode != TM_MODE_MARK) {
        if (app->pen.mode == TM_MODE_FIXRIG)
            tm_text_draw_wrapped(&app->text, TM_FONT_PROMPT, app->moving.fix_stroke < 0 ? "Tap a stroke, then the bone it belongs to." : "Now tap the bone for the red stroke.",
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
    int nj = app_next_joint(app);
    int text_h = (int)(64 * app->layout.ui);   /* two lines of the prompt font */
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
        tm_render_stroke(img, app->px.mask, &dot, 1, j == nj ? 12.0f * app->layout.ui / xf.scale : 4.0f, xf, c, j == nj ? 0xd0452fu : 0x5a5750u, 255);
    }
    char line[96];
    if (nj >= 0) {
        /* the figure faces us: its left is on the screen's right */
        snprintf(line, sizeof line, "Tap the %s", tm_skeleton_joint_name(nj));
    } else {
        snprintf(line, sizeof line, "Skeleton done: drag joints to fix, then tap Rig");
    }
    tm_rect_t tb = { box.x, box.y, box.w, text_h };
    tm_text_draw_wrapped(&app->text, TM_FONT_PROMPT, line, tb, COL_TEXT, img->px, img->stride, clip);
}

/* Fix rig: the first tap picks the stroke nearest the pen, the second the
 * bone nearest the pen; the stroke is then moved by that bone alone. */
void app_fixrig_press(tm_app_t *app, tm_sample_t s)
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
        const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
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
    app_canvas_invalidate(app);
    app_dirty_add(app, app->layout.figure_box);
}

/* "Guess skeleton": the blended pose of the figures behind the hint, as a
 * skeleton to adjust (design §1 step 3, beyond the paper). */
/* Guess skeleton: fits the skeleton to the ink of the current frame
 * (motion/guess.h), starting from the hint's pose when there is one.  The
 * fit runs in slices beside the hint (app_guess_work); a change of the
 * frame before it ends drops it. */
void app_skeleton_guess(tm_app_t *app)
{
    float j[TM_DB_POSE_JOINTS][2];
    int prior = app->hint.have && !app->hint.wanted && tm_static_hint_pose(&app->hint.engine, j) > 0;
    const tm_frame_t *f = tm_doc_frame_at(&app->doc, app->doc.cur);
    if (tm_guess_begin(&app->moving.guess, &app->doc, app->doc.cur, prior ? (const float (*)[2])j : NULL) ==
        TM_GUESS_EMPTY) {
        tm_app_say(app, "Draw a figure first: there is nothing to guess a skeleton from.");
        return;
    }
    app->moving.guess_pending = 1;
    app->moving.guess_frame = app->doc.order[app->doc.cur];
    app->moving.guess_version = f->version;
    app_buttons_invalidate(app);
}

void app_guess_work(tm_app_t *app)
{
    tm_app_moving_t *mv = &app->moving;
    if (!mv->guess_pending) return;
    const tm_frame_t *f = tm_doc_frame_at(&app->doc, app->doc.cur);
    if (app->doc.order[app->doc.cur] != mv->guess_frame || f->version != mv->guess_version) {
        mv->guess_pending = 0;   /* the drawing changed under it */
        app_buttons_invalidate(app);
        return;
    }
    if (!tm_guess_step(&mv->guess, TM_GUESS_SLICE_UNITS)) return;
    mv->guess_pending = 0;
    app_buttons_invalidate(app);
    tm_sketch_skeleton_t got;
    char msg[300];
    tm_guess_status_t st = tm_guess_result(&mv->guess, &got, msg, sizeof msg);
    if (st == TM_GUESS_EMPTY) { tm_app_say(app, msg); return; }
    tm_app_skel_note_t before;   /* the guess is one undo step */
    note_take(app, &before);
    tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&mv->anim, &app->doc, app->doc.cur);
    if (!sk) return;
    *sk = got;
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk->placed[k] = 1;
        mv->guessed[k] = mv->guess.guessed[k];
    }
    note_push_if_changed(app, &before);
    app->pen.mode = TM_MODE_MARK;
    tm_app_say(app, msg);
    app_canvas_invalidate(app);
    app_dirty_add(app, app->layout.figure_box);
}

static void anim_report(tm_app_t *app, tm_animate_status_t st, tm_doc_status_t ds)
{
    if (st == TM_ANIMATE_DOC_FULL && ds != TM_DOC_OK) tm_app_say(app, tm_doc_status_text(ds));
    else if (st != TM_ANIMATE_OK) tm_app_say(app, tm_animate_status_text(st));
}

void app_anim_next(tm_app_t *app, int n)
{
    tm_doc_status_t ds;
    tm_moving_match_t m;
    memset(&m, 0, sizeof m);
    tm_animate_status_t st = tm_animate_next_frames(&app->moving.anim, &app->doc, n, &ds, &m);
    anim_report(app, st, ds);
    if (st == TM_ANIMATE_OK) {
        /* "Walk, side view, facing left: …"; front and back views face no
         * side; an unsure view is said, so the visitor knows to check */
        char msg[200], name[48];
        const tm_motion_ref_t *c = &app->moving.anim.clips[m.clip];
        app_motion_name(c->label, name, sizeof name);
        int sideways = m.view_class != TM_MOVING_HINT_VIEW_FRONT && m.view_class != TM_MOVING_HINT_VIEW_BACK;
        snprintf(msg, sizeof msg, "%s, %s view%s%s%s: edit this frame, or go on with Next frame.", name,
                 tm_moving_hint_view_name(m.view_class), sideways ? ", facing " : "",
                 sideways ? (m.facing_right ? "right" : "left") : "",
                 m.view_unsure ? " (the view is a guess: move the joints if it looks wrong)" : "");
        tm_app_say(app, msg);
    }
    app->moving.rig_view = 0;
    app->pen.mode = TM_MODE_DRAW;
    app_frame_changed(app);
}

void app_mark_toggle(tm_app_t *app)
{
    if (app->pen.mode == TM_MODE_MARK) {
        app->pen.mode = TM_MODE_DRAW;
    } else {
        app->pen.mode = TM_MODE_MARK;
        app->moving.rig_view = 0;
        if (!tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur)) {
            tm_animate_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
            memset(app->moving.guessed, 0, sizeof app->moving.guessed);
        }
    }
    app_canvas_invalidate(app);
    app_dirty_add(app, app->layout.figure_box);
}

void app_rig_now(tm_app_t *app, int view)
{
    tm_animate_status_t st = tm_animate_rig(&app->moving.anim, &app->doc);
    anim_report(app, st, TM_DOC_OK);
    app->moving.rig_view = st == TM_ANIMATE_OK && view;
    app_canvas_invalidate(app);
}
