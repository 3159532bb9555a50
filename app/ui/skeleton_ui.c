/* skeleton_ui.c — the moving hint's interface (design §1): marking the
 * skeleton joint by joint, guessing it from the static hint, the Rig view
 * and fixing a stroke's bone, and the next frames the motion data
 * suggests.  The skeleton and the joint figure are drawn in compose.c. */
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

void app_mark_untap(tm_app_t *app)
{
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) return;
    for (int k = TM_JOINT_COUNT - 1; k >= 0; k--) {
        int j = tm_skeleton_tap_order[k];
        if (sk->placed[j]) { sk->placed[j] = 0; break; }
    }
    tm_animate_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
    app->doc.changes++;   /* skeletons are saved with the session */
    app_dirty_add(app, app->layout.canvas);
    app_dirty_add(app, app->layout.figure_box);
}

/* A press while marking: grab the nearest joint, or place the next one. */
void app_mark_press(tm_app_t *app, tm_sample_t s)
{
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk) {
        sk = tm_animate_skeleton_new(&app->moving.anim, &app->doc, app->doc.cur);
        memset(app->moving.guessed, 0, sizeof app->moving.guessed);
    }
    if (!sk) return;
    /* While joints are left to place, every press places the next one (in
     * a side view both shoulders sit on the neck, both hips on the
     * pelvis: grabbing the nearest would make them impossible to place);
     * once all are placed, a press grabs the nearest joint to move it. */
    float best = app_next_joint(app) >= 0 ? 0.0f : 16.0f / app->layout.to_screen.scale;   /* 16 px */
    app->moving.drag_joint = -1;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!sk->placed[j]) continue;
        float d = hypotf(sk->joints[j][0] - s.x, sk->joints[j][1] - s.y);
        if (d < best) { best = d; app->moving.drag_joint = j; }
    }
    if (app->moving.drag_joint < 0) {
        int j = app_next_joint(app);
        if (j < 0) return;
        sk->placed[j] = 1;
        app->moving.drag_joint = j;
        app_dirty_add(app, app->layout.figure_box);
    }
    sk->joints[app->moving.drag_joint][0] = s.x;
    sk->joints[app->moving.drag_joint][1] = s.y;
    tm_animate_skeleton_edited(&app->moving.anim, &app->doc, app->doc.cur);
    app->doc.changes++;   /* skeletons are saved with the session */
    app_dirty_add(app, app->layout.canvas);
}

void app_mark_drag(tm_app_t *app, tm_sample_t s)
{
    tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur);
    if (!sk || app->moving.drag_joint < 0) return;
    sk->joints[app->moving.drag_joint][0] = s.x < 0 ? 0 : s.x > TM_DOC_SIZE ? TM_DOC_SIZE : s.x;
    sk->joints[app->moving.drag_joint][1] = s.y < 0 ? 0 : s.y > TM_DOC_SIZE ? TM_DOC_SIZE : s.y;
    app->moving.guessed[app->moving.drag_joint] = 0;
    app->doc.changes++;
    app_dirty_add(app, app->layout.canvas);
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
    tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&mv->anim, &app->doc, app->doc.cur);
    if (!sk) return;
    *sk = got;
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk->placed[k] = 1;
        mv->guessed[k] = mv->guess.guessed[k];
    }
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
