/* bvh.h — motion-capture import: the BVH format and the TraceMove authors'
 * planar ".3d" format, mapped onto the canonical skeleton (skeleton.h).
 *
 * BVH: HIERARCHY (one ROOT, JOINT, End Site, OFFSET, CHANNELS with any
 * order and any count of position and rotation channels on any joint) and
 * MOTION (Frames, Frame Time, one frame of values per line).
 * Forward kinematics, per joint:  M_local = T(t) · R(c1) · R(c2) · ...,
 * rotations in the order the joint's CHANNELS line lists them (degrees,
 * right-handed), where t is the OFFSET with each axis that has a position
 * channel replaced by that channel's value (the convention of the CMU,
 * Bandai and TraceMove files: their position channels hold the offset).
 *
 * Everything read from the bytes is validated; every error is one line
 * "NAME:LINE: what is wrong" (NAME as the caller gave it).  Limits below
 * bound every size; parsing never reads outside the buffer (which need not
 * be NUL-terminated).  Offline code: allocates with malloc; tm_bvh_free
 * releases everything.  Files: bvh_lex.c (tokenizer, errors), bvh_parse.c,
 * bvh_fk.c, joint_names.c (tm_bvh_map), bvh_units.c (tm_bvh_to_motion),
 * tm3d.c.  Depends on skeleton.h, motion_prep.h, libc and libm. */
#ifndef TM_BVH_H
#define TM_BVH_H

#include <stddef.h>

#include "motion_prep.h"
#include "motion/skeleton.h"
#include "tm_status.h"

#define TM_BVH_MAX_JOINTS 512
#define TM_BVH_MAX_FRAMES 1000000
#define TM_BVH_MAX_DEPTH 64
#define TM_BVH_MAX_LINE (1 << 20)          /* bytes in one line           */
#define TM_BVH_MAX_JOINT_CHANNELS 12
#define TM_BVH_MAX_VALUES (1 << 25)        /* frames × channels           */
#define TM_BVH_MAX_FILE (512u << 20)       /* bytes, for tm_bvh_load      */
#define TM_BVH_NAME_MAX 64
#define TM_BVH_ERR_MAX 256                 /* a good size for err buffers */

#define TM_BVH_STATUS_LIST(X)                                            \
    X(TM_BVH_OK, "ok")                                                   \
    X(TM_BVH_ERR_ARGUMENT, "bad argument")                               \
    X(TM_BVH_ERR_IO, "cannot read the file")                             \
    X(TM_BVH_ERR_SYNTAX, "syntax error")                                 \
    X(TM_BVH_ERR_TRUNCATED, "file ends too early")                       \
    X(TM_BVH_ERR_LIMIT, "size above a limit")                            \
    X(TM_BVH_ERR_VALUE, "bad number")                                    \
    X(TM_BVH_ERR_COUNT, "wrong number of values")                        \
    X(TM_BVH_ERR_NOMEM, "out of memory")                                 \
    X(TM_BVH_ERR_MAPPING, "joints missing for the canonical skeleton")   \
    X(TM_BVH_ERR_UNITS, "unknown units")

typedef enum {
    TM_BVH_STATUS_LIST(TM_STATUS_ENUM_ITEM)
} tm_bvh_status_t;

const char *tm_bvh_status_text(tm_bvh_status_t status);

typedef enum {
    TM_BVH_XPOS, TM_BVH_YPOS, TM_BVH_ZPOS,
    TM_BVH_XROT, TM_BVH_YROT, TM_BVH_ZROT
} tm_bvh_channel_t;

typedef struct {
    char name[TM_BVH_NAME_MAX];
    int parent;                 /* index, -1 for the root; parents first   */
    int line;                   /* line of its ROOT/JOINT keyword           */
    float offset[3];
    int n_channels;
    int first_channel;          /* index of its first value in a frame     */
    unsigned char channel[TM_BVH_MAX_JOINT_CHANNELS]; /* tm_bvh_channel_t */
    int has_end;                /* 1 when it has an End Site               */
    float end_offset[3];
} tm_bvh_joint_t;

typedef struct {
    int n_joints;
    tm_bvh_joint_t *joints;
    int n_channels;             /* values per frame                        */
    int n_frames;
    double frame_time;          /* seconds                                 */
    float *values;              /* [n_frames][n_channels]                  */
    /* Complete frame lines after the declared count, ignored: some
     * exporters write one more frame than "Frames:" says (Debian's
     * assimp Boxing_Toes.bvh). Anything else after the frames is an error. */
    int extra_frames;
} tm_bvh_t;

/* Parses a BVH file held in memory.  name is used in error messages.
 * On failure bvh is left empty (safe to free) and err holds one line. */
tm_bvh_status_t tm_bvh_parse(tm_bvh_t *bvh, const char *data, size_t size,
                             const char *name, char *err, size_t err_size);
/* Reads and parses the file at path. */
tm_bvh_status_t tm_bvh_load(tm_bvh_t *bvh, const char *path, char *err,
                            size_t err_size);
void tm_bvh_free(tm_bvh_t *bvh);

/* Joint index by exact (case-sensitive) name, or -1. */
int tm_bvh_find_joint(const tm_bvh_t *bvh, const char *name);

/* Forward kinematics of one frame (clamped to the valid range), in file
 * units.  pos: [n_joints][3].  end_pos (optional): [n_joints][3], the End
 * Site of each joint, or the joint itself when it has none. */
void tm_bvh_pose(const tm_bvh_t *bvh, int frame, float *pos, float *end_pos);

/* Which BVH joint gives each canonical joint.  The head is the midpoint of
 * joint[TM_JOINT_HEAD] and its End Site when it has one. */
typedef struct {
    int joint[TM_JOINT_COUNT];
} tm_bvh_map_t;

/* Maps by name aliases (case-insensitive, "prefix:" ignored) for the CMU
 * MotionBuilder and 3dsMax conventions, Daz, Bandai, iClone and Mixamo,
 * checked against the hierarchy; the trunk joints are found from the
 * structure (see joint_names.c).  name is used in the error message, which names
 * every canonical joint that is missing. */
tm_bvh_status_t tm_bvh_map(const tm_bvh_t *bvh, tm_bvh_map_t *map,
                           const char *name, char *err, size_t err_size);

typedef struct {
    float unit_scale;  /* metres per file unit; 0: detect from body height */
} tm_bvh_options_t;

/* The unit rule.  raw_height: tm_skeleton_height in file units (the sum of
 * the leg and trunk bones, so any pose gives the standing height).  The
 * candidates are the units of the conventions we meet: metres, centimetres
 * (Bandai, iClone, Daz, Rokoko), the CMU unit (1/0.45 inch ≈ 0.0564 m),
 * inches and millimetres.  Of those that give an adult standing height
 * (TM_BVH_STATURE_MIN .. MAX), the one nearest TM_MOTION_NOMINAL_HEIGHT
 * wins, in that order on a tie.  When none does, but one gives a height
 * within TM_BVH_UNIT_SPAN times the nominal stature either way, the file
 * has units of its own (e.g. the AnimatedDrawings "fair" rig, 40-48 units
 * tall) and is scaled to the nominal stature.  Returns metres per file
 * unit, or 0 when the body fits no unit at all. */
#define TM_BVH_STATURE_MIN 1.40f
#define TM_BVH_STATURE_MAX 2.10f
#define TM_BVH_UNIT_SPAN 4.0f
float tm_bvh_unit_scale(float raw_height);

/* Map + forward kinematics of every frame + units + up axis: fills out with
 * the canonical joints in metres, +Y up (files with Z or X up are turned).
 * Units come from tm_bvh_unit_scale of the body height at frame 0 when
 * options is NULL or its unit_scale is 0; a body it cannot scale is an
 * error (TM_BVH_ERR_UNITS). */
tm_bvh_status_t tm_bvh_to_motion(const tm_bvh_t *bvh,
                                 const tm_bvh_options_t *options,
                                 const char *name, tm_motion3d_t *out,
                                 char *err, size_t err_size);

/* Convenience: load + to_motion. */
tm_bvh_status_t tm_bvh_load_motion(const char *path,
                                   const tm_bvh_options_t *options,
                                   tm_motion3d_t *out, char *err,
                                   size_t err_size);

/* ---- the authors' planar format ("walk.3d", "walk.3drun") ----------------
 * One frame a line: 26 nodes × (x y z), root-centred, already projected to
 * 2D (z ≈ 0).  Nodes (1-based, as in their skeleton figure): 1–6 pelvis,
 * spine, upper spine, neck, head, head top; 7–11 left collar, shoulder,
 * elbow, wrist, hand tip; 12–16 the same on the right; 17–21 left hip,
 * knee, ankle, ball, toe; 22–26 the same on the right.  The sides were
 * identified against the authors' walk.bvh, which the files were made from.
 * The vertical sign is detected from the data (head above the ankles);
 * units are canvas pixels, scaled so the body is TM_MOTION_NOMINAL_HEIGHT. */
#define TM_TM3D_NODES 26
#define TM_TM3D_DEFAULT_FPS 30.0f

tm_bvh_status_t tm_tm3d_parse(const char *data, size_t size, const char *name,
                              float fps, tm_motion3d_t *out, char *err,
                              size_t err_size);
tm_bvh_status_t tm_tm3d_load(const char *path, float fps, tm_motion3d_t *out,
                             char *err, size_t err_size);

#endif
