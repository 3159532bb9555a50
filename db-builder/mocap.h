/* mocap.h — motion-capture sources of `tracemove-db build` (design §6):
 * which clips to cut from which files, and the prepared clips.
 *
 * A clip spec is a file, a label and a time range: "walk = 01_03 from
 * 0.0 s to 2.5 s" (design §6).  Specs come from
 *   --bvh FILE[:LABEL[:T0:T1]]   (T1 may be "end", T0 "auto"),
 *   --3d FILE[:LABEL]            the authors' planar format (bvh.h),
 *   --clips FILE                 lines "PATH LABEL T0 T1 [NAME]", '#'
 *                                comments; a relative PATH is relative to
 *                                the clips file's folder; a PATH containing
 *                                ".3d" and not ending in ".bvh" is planar,
 *   --mocap-index FILE           a tab-separated motion index whose header
 *                                names a "file" and a "label" column (the
 *                                shared data's mocap/index.tsv; other
 *                                columns are ignored): every clip listed,
 *                                whole, from T0 = auto.
 * T0 "auto" is the lead-in rule (tm_motion_lead_in, motion_prep.h): a
 * prepended T-pose and a standing start are cut by what the motion does,
 * not by hand-picked times.
 * Each spec becomes one clip prepared by app/io/motion_prep.c at the project frame
 * rate and views, plus its mirror image (tm_clip2d_mirror).  The 3D source
 * motion stays loaded (shared by clips of the same file) because the
 * mannequin renderer poses the figure from the 3D joints; mocap_clip_pose3d
 * gives them in the clip's aligned frame (motion_prep.h: facing +Z, root of the
 * first frame at x = z = 0), so a rendered pose equals the clip's own
 * projected joints.
 *
 * Builder-only; allocates.  Depends on io/bvh.h, io/motion_prep.h. */
#ifndef TM_DB_MOCAP_H
#define TM_DB_MOCAP_H

#include <stddef.h>

#include "io/motion_prep.h"
#include "io/hintdb_writer.h"
#include "shadow/hintdb.h"

#define TM_MOCAP_PATH_MAX 1024

typedef enum { TM_MOCAP_BVH = 0, TM_MOCAP_PLANAR = 1 } tm_mocap_kind_t;

typedef struct {
    tm_mocap_kind_t kind;
    char path[TM_MOCAP_PATH_MAX];
    char label[TM_MOTION_LABEL_MAX];
    char name[TM_MOTION_NAME_MAX];   /* "" = made from file and range      */
    float t0, t1;                    /* seconds; t1 < 0: to the end        */
    int auto_start;                  /* 1: t0 from tm_motion_lead_in       */
} tm_mocap_spec_t;

/* time_parse's value for "auto" */
#define TM_MOCAP_AUTO (-2.0f)
#define TM_MOCAP_INDEX_MAX_COLUMNS 32

/* One loaded source file (shared by its clips). */
typedef struct {
    char path[TM_MOCAP_PATH_MAX];
    tm_mocap_kind_t kind;
    tm_motion3d_t m3;
} tm_mocap_motion_t;

/* One prepared clip and its mirror image. */
typedef struct {
    const tm_mocap_motion_t *motion;
    tm_clip2d_t clip, mirror;
    float cphi, sphi, ox, oz;        /* world → clip alignment (motion_prep.h) */
    char source[TM_MOTION_NAME_MAX]; /* base name of the file, for images */
} tm_mocap_clip_t;

/* Parses "FILE[:LABEL[:T0:T1]]" (kind sets the default).  0 ok; -1 with
 * one line in err. */
int mocap_spec_parse(const char *arg, tm_mocap_kind_t kind, tm_mocap_spec_t *out,
                     char *err, size_t err_size);

/* Reads a clips file; *out is malloc'd (*n specs).  0 ok; -1 with err
 * naming the file and line. */
int mocap_clips_file_read(const char *path, tm_mocap_spec_t **out, int *n,
                          char *err, size_t err_size);

/* Reads a motion index (see above); *out is malloc'd (*n specs, each with
 * auto_start).  0 ok; -1 with one sentence in err naming the file and the
 * line. */
int mocap_index_read(const char *path, tm_mocap_spec_t **out, int *n, char *err, size_t err_size);

/* A set of loaded motions (a file loaded once for all its clips). */
typedef struct {
    tm_mocap_motion_t **motions;
    int n, cap;
} tm_mocap_cache_t;

/* Loads (or finds) the spec's file and prepares its clip.  0 ok; -1 with
 * one line in err. */
int mocap_clip_load(tm_mocap_cache_t *cache, const tm_mocap_spec_t *spec,
                    const tm_motion_params_t *params, tm_mocap_clip_t *out,
                    char *err, size_t err_size);
void mocap_clip_free(tm_mocap_clip_t *c);
void mocap_cache_free(tm_mocap_cache_t *cache);

/* The database writer's input for a prepared clip (k: c->clip or
 * c->mirror): the one tm_clip2d_t → tm_db_clip_in_t conversion
 * (motion_prep.h, "the clip chain").  bones[TM_JOINT_COUNT] receives the
 * per-joint bone lengths (joint 0, the root, has none: 0) that in points
 * to, so it must outlive in. */
void mocap_clip_db_input(const tm_clip2d_t *k, float bones[TM_JOINT_COUNT],
                         tm_db_clip_in_t *in);

/* The 3D canonical joints of animation frame f of the clip, in the clip's
 * aligned frame: out[TM_JOINT_COUNT][3], metres, +Y up. */
void mocap_clip_pose3d(const tm_mocap_clip_t *c, int f, float *out);

#endif
