/* animate.c — see animate.h. */
#include "animate.h"

#include <string.h>

#include "skeleton.h"

const char *tm_animate_status_text(tm_animate_status_t s)
{
    switch (s) {
    case TM_ANIMATE_OK: return "";
    case TM_ANIMATE_NO_SKELETON: return "Mark the skeleton first: tap Skeleton, then tap each joint the screen names.";
    case TM_ANIMATE_NO_MOTION: return "The hint database has no motion of this kind; choose another motion.";
    case TM_ANIMATE_MATCH_FAILED: return "No motion-capture pose fits this skeleton; move a joint and try again.";
    case TM_ANIMATE_RIG_FAILED: return "The drawing could not be bound to the skeleton (too many points in this frame).";
    case TM_ANIMATE_DOC_FULL: return "This drawing is full: no room for new frames. Delete a frame to go on.";
    }
    return "";
}

void tm_animate_forget(tm_animate_t *a)
{
    memset(a->frames, 0, sizeof a->frames);
}

static void animate_setup(tm_animate_t *a, const tm_db_t *db)
{
    a->db = db;
    a->n_labels = 0;
    a->label = 0;
    a->travel = 0;
    a->method = TM_MOVING_HINT_METHOD_ANGLE;
    a->set.clips = a->clips;
    a->set.n_clips = 0;
    a->mark_next = 0;
    a->mark_view = 0;
    a->mark_used = 0;
    a->fitting = 0;
    tm_animate_forget(a);
    if (!db) return;
    uint32_t n = tm_db_clip_count(db);
    for (uint32_t c = 0; c < n && a->set.n_clips < TM_MOVING_HINT_MAX_CLIPS; c++) {
        tm_db_clip_t dc;
        if (tm_db_clip_get(db, c, &dc) != 0 || dc.joint_count != TM_JOINT_COUNT || dc.frame_count < 2 ||
            dc.view_count < 1)
            continue;
        tm_motion_ref_t *r = &a->clips[a->set.n_clips++];
        r->name = dc.name;
        r->label = dc.label;
        r->fps = dc.fps;
        r->n_frames = (int)dc.frame_count;
        r->n_views = (int)dc.view_count;
        r->mirrored = (int)dc.mirrored;
        r->yaw_deg = dc.view_yaw;
        r->joints = dc.joints;
        /* travel needs the root per view per frame */
        r->root = dc.root_dim == 2 * dc.view_count ? dc.root : NULL;
        r->misread = NULL;
        r->blend_n = 0;
        /* the clip's height: the mean projected height of its first view
         * (the matcher needs it only as a scale for travel and costs) */
        double h = 0;
        for (int f = 0; f < r->n_frames; f++) h += tm_skeleton_height(tm_motion_ref_joints(r, f, 0), 2);
        r->height = (float)(h / r->n_frames);
        int known = 0;
        for (int l = 0; l < a->n_labels; l++)
            if (!strcmp(a->labels[l], dc.label)) known = 1;
        if (!known && a->n_labels < TM_ANIMATE_MAX_LABELS) a->labels[a->n_labels++] = dc.label;
    }
    /* which clips loop, where walks that stop should be left (once, here,
     * not at a clip's end) */
    tm_moving_hint_measure_clips(a->clips, a->set.n_clips);
    /* the blend is fitted once the clips are marked (tm_animate_mark_step) */
    tm_moving_blend_fit_begin(&a->fit, a->clips, a->set.n_clips);
    a->fitting = a->set.n_clips > 0;
    /* walking first: it is what most visitors try */
    for (int l = 0; l < a->n_labels; l++)
        if (!strcmp(a->labels[l], "walk")) a->label = l;
}

void tm_animate_init_deferred(tm_animate_t *a, const tm_db_t *db) { animate_setup(a, db); }

void tm_animate_init(tm_animate_t *a, const tm_db_t *db)
{
    animate_setup(a, db);
    /* the poses whose view the sketch reading gets wrong */
    while (tm_animate_mark_step(a, 1L << 30)) {}
    /* then the blend of the moving hint's predictors */
    while (tm_animate_fit_step(a, 1L << 30)) {}
}

int tm_animate_mark_step(tm_animate_t *a, long frame_views)
{
    /* a view at a time: a clip of many frames and views must not make one
     * slice long; the clip's marks count once all its views are written */
    long done = 0;
    while (a->mark_next < a->set.n_clips && (done == 0 || done < frame_views)) {
        tm_motion_ref_t *c = &a->clips[a->mark_next];
        long need = tm_moving_hint_mark_clip_size(c);
        if (need == 0 || need > (long)sizeof a->misread - a->mark_used) {
            c->misread = NULL;   /* nothing to mark, or it does not fit: unmarked */
            a->mark_next++;
            a->mark_view = 0;
            continue;
        }
        uint8_t *pool = a->misread + a->mark_used;
        tm_moving_hint_mark_views(c, pool, a->mark_view, a->mark_view + 1);
        done += c->n_frames;
        if (++a->mark_view == c->n_views) {
            c->misread = pool;
            a->mark_used += need;
            a->mark_next++;
            a->mark_view = 0;
        }
    }
    return a->mark_next < a->set.n_clips;
}

int tm_animate_fit_step(tm_animate_t *a, long frame_views)
{
    /* a training sketch (or a piece of a solve) at a time, each about a
     * slice of marking's worth */
    long done = 0;
    while (a->fitting && (done == 0 || done < frame_views)) {
        a->fitting = tm_moving_blend_fit_step(&a->fit);
        done += TM_ANIMATE_MARK_SLICE;
    }
    return a->fitting;
}

const char *tm_animate_label(const tm_animate_t *a)
{
    return a->n_labels ? a->labels[a->label] : "";
}

void tm_animate_next_label(tm_animate_t *a)
{
    if (a->n_labels) a->label = (a->label + 1) % a->n_labels;
}

static tm_animate_frame_t *entry(tm_animate_t *a, const tm_doc_t *doc, uint32_t i, int create)
{
    if (i >= doc->n_frames) return NULL;
    tm_frame_id_t id = doc->order[i];
    tm_animate_frame_t *e = &a->frames[id & 0xffffu];
    if (e->frame == id) return e;
    if (!create) return NULL;
    memset(e, 0, sizeof *e);
    e->frame = id;
    return e;
}

tm_sketch_skeleton_t *tm_animate_skeleton(tm_animate_t *a, const tm_doc_t *doc, uint32_t i)
{
    tm_animate_frame_t *e = entry(a, doc, i, 0);
    return e ? &e->skel : NULL;
}

tm_sketch_skeleton_t *tm_animate_skeleton_new(tm_animate_t *a, const tm_doc_t *doc, uint32_t i)
{
    tm_animate_frame_t *e = entry(a, doc, i, 1);
    if (!e) return NULL;
    memset(&e->skel, 0, sizeof e->skel);
    e->predicted = 0;
    return &e->skel;
}

void tm_animate_skeleton_edited(tm_animate_t *a, const tm_doc_t *doc, uint32_t i)
{
    tm_animate_frame_t *e = entry(a, doc, i, 0);
    if (e) e->predicted = 0;
}

tm_animate_status_t tm_animate_rig(tm_animate_t *a, tm_doc_t *doc)
{
    tm_sketch_skeleton_t *s = tm_animate_skeleton(a, doc, doc->cur);
    if (!s || !tm_sketch_skeleton_complete(s)) return TM_ANIMATE_NO_SKELETON;
    return tm_rig_bind_frame(&a->rig, doc, doc->cur, s) == TM_RIG_OK ? TM_ANIMATE_OK : TM_ANIMATE_RIG_FAILED;
}

/* New frames after the current one by the paper's Algorithm 1: step on
 * step from the current skeleton, matching again where the clip ends. */
/* Deforms the rigged strokes into a new frame after the current one, posed
 * as next, and records where that pose came from (clip, its position t,
 * the match).  NULL when the document is full (*doc_status says why). */
static tm_animate_frame_t *new_frame(tm_animate_t *a, tm_doc_t *doc, const tm_sketch_skeleton_t *next,
                                     const tm_moving_match_t *m, int clip, int t, tm_doc_status_t *doc_status)
{
    tm_doc_status_t ds = TM_DOC_OK;
    if (tm_rig_deform_frame(&a->rig, doc, (const float (*)[2])next->joints, TM_RIG_NEW_FRAME, &ds) != TM_RIG_OK) {
        if (doc_status) *doc_status = ds;
        return NULL;
    }
    tm_animate_frame_t *ne = entry(a, doc, doc->cur, 1);
    ne->skel = *next;
    ne->predicted = 1;
    ne->clip = clip;
    ne->view = m->view;
    ne->t = t;
    ne->match = *m;
    return ne;
}

static tm_animate_status_t next_frames_paper(tm_animate_t *a, tm_doc_t *doc, int n, tm_moving_match_t m, int t,
                                          const tm_sketch_skeleton_t *start, tm_doc_status_t *doc_status)
{
    const char *label = tm_animate_label(a);
    tm_moving_hint_options_t opt = { a->travel, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_PAPER };
    tm_sketch_skeleton_t cur = *start;
    for (int k = 0; k < n; k++) {
        const tm_motion_ref_t *clip = &a->clips[m.clip];
        if (t + 1 >= clip->n_frames) {
            /* the clip ends: find where this pose goes on, anywhere in the
             * motion (a walk has more than one cycle to offer) */
            tm_moving_match_t again;
            if (tm_moving_hint_match(&a->set, label, &cur, &again) != TM_MOVING_HINT_OK) break;
            m = again;
            t = m.frame;
        }
        tm_sketch_skeleton_t next;
        t = tm_moving_hint_next(&a->set, &m, t, &opt, &cur, &next);
        tm_animate_frame_t *ne = new_frame(a, doc, &next, &m, m.clip, t, doc_status);
        if (!ne) return TM_ANIMATE_DOC_FULL;
        ne->cursor.clip = -1;
        cur = next;
    }
    return TM_ANIMATE_OK;
}

tm_animate_status_t tm_animate_next_frames(tm_animate_t *a, tm_doc_t *doc, int n, tm_doc_status_t *doc_status,
                                     tm_moving_match_t *match_out)
{
    if (doc_status) *doc_status = TM_DOC_OK;
    uint32_t src = doc->cur;
    tm_animate_frame_t *e = entry(a, doc, src, 0);
    if (!e || !tm_sketch_skeleton_complete(&e->skel)) return TM_ANIMATE_NO_SKELETON;
    if (!a->set.n_clips) return TM_ANIMATE_NO_MOTION;
    const char *label = tm_animate_label(a);
    tm_moving_match_t m;
    int t;
    if (e->predicted && e->clip >= 0 && e->clip < a->set.n_clips && !strcmp(a->clips[e->clip].label, label)) {
        m = e->match;   /* go on along the clip that made this frame */
        t = e->t;
    } else {
        /* The frame before, when it has a skeleton, gives the figure's
         * motion: which way and how fast it goes (tm_moving_hint_match2). */
        tm_animate_frame_t *pe = src > 0 ? entry(a, doc, src - 1, 0) : NULL;
        const tm_sketch_skeleton_t *prev = pe && tm_sketch_skeleton_complete(&pe->skel) ? &pe->skel : NULL;
        tm_moving_hint_status_t ms = tm_moving_hint_match2(&a->set, label, &e->skel, prev, &m);
        if (ms != TM_MOVING_HINT_OK) return ms == TM_MOVING_HINT_ERR_NO_MOTION ? TM_ANIMATE_NO_MOTION : TM_ANIMATE_MATCH_FAILED;
        t = m.frame;
    }
    if (match_out) *match_out = m;
    if (tm_rig_bind_frame(&a->rig, doc, src, &e->skel) != TM_RIG_OK) return TM_ANIMATE_RIG_FAILED;
    if (a->method == TM_MOVING_HINT_METHOD_PAPER) return next_frames_paper(a, doc, n, m, t, &e->skel, doc_status);
    /* The default: every new pose from the anchor through the cursor. */
    tm_moving_hint_cursor_t cur;
    if (e->predicted && e->cursor.clip >= 0 && e->cursor.clip < a->set.n_clips &&
        !strcmp(a->clips[e->cursor.clip].label, label)) {
        cur = e->cursor;   /* go on from the anchor that made this frame */
    } else {
        tm_moving_match_t at = m;
        at.frame = t;   /* from where the clip stands (a paper-made frame) */
        if (tm_moving_hint_cursor_start(&a->set, &at, &e->skel, &cur) != 0) return TM_ANIMATE_MATCH_FAILED;
    }
    for (int k = 0; k < n; k++) {
        tm_sketch_skeleton_t next;
        if (tm_moving_hint_cursor_step(&a->set, &cur, a->travel, &next) < 0) break;
        tm_animate_frame_t *ne = new_frame(a, doc, &next, &m, cur.clip, cur.t, doc_status);
        if (!ne) return TM_ANIMATE_DOC_FULL;
        ne->cursor = cur;
    }
    return TM_ANIMATE_OK;
}
