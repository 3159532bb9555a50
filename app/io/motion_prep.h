/* motion_prep.h — motion preparation for the moving pose hint (design §4.2).
 *
 * Input: a tm_motion3d_t, the canonical joints of every source sample in
 * 3D (from bvh.h, or the authors' planar .3d files).  Output: a tm_clip2d_t,
 * the plain arrays the db-builder serialises (design §5, "motion clips"):
 * 2D root-centred joints per animation frame and view, the root trajectory,
 * bone lengths.
 *
 * The clip chain, one conversion at each boundary:
 *   file → tm_bvh_t (bvh.h, the parsed file, file units)
 *        → tm_motion3d_t (tm_bvh_to_motion, tm_tm3d_parse: canonical joints,
 *          3D, metres)
 *        → tm_clip2d_t (tm_motion_prepare, here: 2D per frame and view)
 *        → tm_db_clip_in_t (db-builder mocap_clip_db_input) written to the
 *          database, read back as tm_db_clip_t (shadow/hintdb.h, pointers
 *          into the mapping)
 *        → tm_motion_ref_t (moving_hint.h, the matcher's read-only view;
 *          motion/animate.c fills it from tm_db_clip_t, and
 *          tm_motion_ref_from_clip2d from a tm_clip2d_t for the tests and
 *          tools that skip the database).
 *
 * Coordinate conventions
 *   3D (tm_motion3d_t.pos): metres, right-handed, +Y up.  Not root-centred:
 *     the root moves through the capture volume.
 *   Clip alignment: before projecting, a 3D clip is turned about +Y so the
 *     character's mean facing direction over the clip range is +Z (its left
 *     is then +X), and moved so the root at the first frame is at x = z = 0.
 *   View yaw θ (degrees): an orthographic camera circling the vertical axis.
 *     screen x = X cos θ − Z sin θ,   screen y = −Y  (y grows downward,
 *     like the screen).  θ = 0: front view (the character faces the viewer,
 *     its left arm on screen right); θ = 90: side view, character faces
 *     screen left (like the authors' walking figures); θ = 180: back view;
 *     θ = 270: side view facing right.
 *   joints[f][v][j]: screen position of joint j minus that of the root at
 *     the same frame (so the root is always (0, 0)), metres.
 *   root[f][v]: screen position of the root at frame f minus at frame 0,
 *     metres ("travel" mode: the displacement from frame t to t + 1 is
 *     root[t + 1] − root[t]; see tm_clip2d_root_step).
 *   Planar sources (already 2D, z = 0) are not re-aligned and give a single
 *     view at θ = 0, i.e. exactly as recorded.
 *   Mirroring negates screen x and swaps left and right joints, so a
 *     mirrored clip is again a correctly labelled person (a walk to the left
 *     becomes a walk to the right); its view yaw becomes 360° − θ.
 *
 * Time: frame k of a clip is at source time t0 + k / fps.  "The next frame"
 * is one animation frame later at the project frame rate (default 12 fps),
 * not one mocap sample later (design §4.2).  Between source samples the 3D
 * joint positions are interpolated linearly.
 *
 * Limits: TM_MOTION_MAX_VIEWS views; clips up to TM_MOTION_MAX_FRAMES.
 * Offline code: allocates with malloc; tm_clip2d_free releases everything.
 * Depends on skeleton.h and tm_config.h (TM_DEFAULT_FPS). */
#ifndef TM_MOTION_PREP_H
#define TM_MOTION_PREP_H

#include <stddef.h>

#include "motion/skeleton.h"
#include "tm_status.h"

#define TM_MOTION_MAX_VIEWS 16
#define TM_MOTION_MAX_FRAMES 100000   /* animation frames in one clip */
#define TM_MOTION_DEFAULT_VIEWS 8     /* every 45°, side views included */
#define TM_MOTION_NAME_MAX 64
#define TM_MOTION_LABEL_MAX 32
/* Body height assumed for sources whose units are unknown (the authors'
 * planar files are in canvas pixels): a typical adult stature. */
#define TM_MOTION_NOMINAL_HEIGHT 1.70f

#define TM_MOTION_STATUS_LIST(X)                                        \
    X(TM_MOTION_OK, "ok")                                               \
    X(TM_MOTION_ERR_ARGUMENT, "bad argument")                           \
    X(TM_MOTION_ERR_RANGE, "time range outside the motion")             \
    X(TM_MOTION_ERR_LIMIT, "clip too long")                             \
    X(TM_MOTION_ERR_NOMEM, "out of memory")

typedef enum {
    TM_MOTION_STATUS_LIST(TM_STATUS_ENUM_ITEM)
} tm_motion_status_t;

const char *tm_motion_status_text(tm_motion_status_t status);

/* Canonical joints per source sample, 3D, metres, +Y up. */
typedef struct {
    char name[TM_MOTION_NAME_MAX]; /* source, e.g. the file's base name  */
    float fps;                     /* source samples per second          */
    int n_frames;                  /* source samples                     */
    int planar;                    /* 1: 2D source, z = 0 (one view)     */
    float unit_scale;              /* metres per source unit, applied    */
    float *pos;                    /* [n_frames][TM_JOINT_COUNT][3]      */
} tm_motion3d_t;

/* Allocates pos for n_frames (zeroed); 0 on success, -1 on failure. */
int tm_motion3d_alloc(tm_motion3d_t *m, int n_frames);
void tm_motion3d_free(tm_motion3d_t *m);

/* A labelled time range of a source: "walk = 01_03 from 0.0 s to 2.5 s".
 * t1 < 0 means "to the end"; t1 beyond the end is clamped to the end. */
typedef struct {
    const char *label;   /* walk, run, jump, ...                     */
    const char *name;    /* clip name; NULL: "<source>@<t0>"         */
    float t0, t1;        /* seconds from the source's first sample   */
} tm_clip_range_t;

typedef struct {
    float fps;            /* project frame rate (TM_DEFAULT_FPS)             */
    int n_views;          /* yaw views, evenly spaced over 360°              */
    float yaw0_deg;       /* yaw of view 0 (0: front)                        */
} tm_motion_params_t;

/* One prepared clip.  Arrays are row-major in the order of the brackets. */
typedef struct {
    char name[TM_MOTION_NAME_MAX];
    char label[TM_MOTION_LABEL_MAX];
    float fps;                     /* animation frames per second        */
    int n_frames;                  /* animation frames                   */
    int n_views;
    int mirrored;                  /* 1: left/right swapped, x negated   */
    int planar;                    /* 1: from a 2D source                */
    float t0, t1;                  /* source time of frames 0 and n-1, s */
    float height;                  /* mean tm_skeleton_height, 3D, m     */
    float yaw_deg[TM_MOTION_MAX_VIEWS];
    /* Mean over frames of each bone's length (bone i: tm_skeleton_bones[i])
     * in 3D and as projected in each view (foreshortened), metres. */
    float bone_len3d[TM_BONE_COUNT];
    float bone_len2d[TM_MOTION_MAX_VIEWS][TM_BONE_COUNT];
    float *joints;                 /* [n_frames][n_views][TM_JOINT_COUNT][2] */
    float *root;                   /* [n_frames][n_views][2]                 */
} tm_clip2d_t;

void tm_motion_params_default(tm_motion_params_t *p);

/* Joint positions at source time t (seconds), linear between samples and
 * clamped to the first/last sample.  out: [TM_JOINT_COUNT][3]. */
void tm_motion_sample(const tm_motion3d_t *m, double t, float *out);

/* Orthographic projection of TM_JOINT_COUNT 3D joints at view yaw (degrees),
 * conventions above; not root-centred.  out: [TM_JOINT_COUNT][2]. */
void tm_motion_project(const float *pos3, float yaw_deg, float *out2);

/* Mean facing direction of the character over source times [t0, t1], as the
 * yaw (degrees, about +Y, 0 = facing +Z, 90 = facing +X). */
float tm_motion_facing_yaw(const tm_motion3d_t *m, float t0, float t1);

/* The lead-in rule: the source time (s) where the motion proper starts,
 * for clips cut without hand-picked times.
 *  1. Prepended poses: a leading sample from which some joint jumps more
 *     than TM_MOTION_LEAD_JUMP m (relative to the root) to the next, and
 *     by more than TM_MOTION_LEAD_JUMP_RATIO times the step after that, is
 *     not motion but a pose a converter put first (the T-pose at frame 0
 *     of CMU 01_01 and iClone 007_03); up to TM_MOTION_LEAD_MAX_POSES.
 *  2. Standing still: from there, samples are dropped while neither the
 *     root nor any joint relative to the root has moved more than
 *     TM_MOTION_LEAD_STILL m from that first pose; the clip starts at the
 *     last such sample, just before the motion departs from it, when the
 *     stillness lasted TM_MOTION_LEAD_MIN_STILL s or more (a walk that
 *     starts at once loses nothing).
 * Never more than half the motion: a clip that is mostly still keeps it.
 * 0 for a motion that starts at once. */
#define TM_MOTION_LEAD_JUMP 0.20f
#define TM_MOTION_LEAD_JUMP_RATIO 4.0f
#define TM_MOTION_LEAD_MAX_POSES 3
#define TM_MOTION_LEAD_STILL 0.10f
#define TM_MOTION_LEAD_MIN_STILL 0.25f
float tm_motion_lead_in(const tm_motion3d_t *m);

/* Builds one clip from a source time range.  On error fills err (one line)
 * and leaves out empty. */
tm_motion_status_t tm_motion_prepare(const tm_motion3d_t *src,
                                     const tm_clip_range_t *range,
                                     const tm_motion_params_t *params,
                                     tm_clip2d_t *out, char *err,
                                     size_t err_size);

/* dst = src mirrored (see above).  dst must not be src. */
tm_motion_status_t tm_clip2d_mirror(const tm_clip2d_t *src, tm_clip2d_t *dst);

void tm_clip2d_free(tm_clip2d_t *clip);

/* Pointer to the TM_JOINT_COUNT × 2 floats of frame f, view v. */
static inline float *tm_clip2d_joints(const tm_clip2d_t *c, int f, int v)
{
    return c->joints + ((size_t)f * (size_t)c->n_views + (size_t)v) *
                           (TM_JOINT_COUNT * 2);
}

/* Root displacement from frame f to f + 1 in view v (0 at the last frame). */
void tm_clip2d_root_step(const tm_clip2d_t *c, int f, int v, float out[2]);

#endif
