/* mannequin.h — figures rendered from motion capture (design §6): a
 * volumetric "artist's mannequin" posed by the 16 canonical 3D
 * joints of one frame and drawn like the authors' edge images.
 *
 * The body is 19 convex parts: capsules for the limbs, neck and waist,
 * ellipsoids for head, chest, pelvis and hands, spheres at the shoulders;
 * sizes are fractions of the clip's body height (Drillis & Contini-style
 * proportions), so one clip keeps one body through its frames.
 * Rendering is an orthographic software rasteriser at 2× supersampling:
 * for every sample the front-most part (depth buffer) and its id are kept;
 * an edge is drawn where the id changes to the background (silhouette) or
 * to another part with a depth jump (occlusion contour: an arm in front of
 * the chest); parts that merely touch (thigh into pelvis, shin into thigh)
 * meet without a line, as in a drawing.  Edges are widened, box-filtered to
 * 300×300 (anti-aliased) and drawn dark on white.
 *
 * Normalisation: the figure's exact bounding box (union of the parts'
 * exact screen boxes) is scaled so its height is TM_MQ_FILL of the image
 * (or its width 90 % when wider) and centred.  The 2D pose returned is the
 * canonical joints under the same projection and normalisation, in image
 * pixels (y down): exactly the pose drawn.
 *
 * Projection (motion_prep.h conventions): screen x = X cos θ − Z sin θ,
 * y = −Y, depth toward the viewer d = X sin θ + Z cos θ.
 *
 * Stick figures (tm_mq_render_stick): the same pose, normalised the same
 * way, drawn as visitors draw people: a line along every bone and a head
 * circle, so a stick-figure drawing finds its pose (an outline draws two
 * edges a limb, which edge-patch descriptors match poorly to one line).
 *
 * No allocation: the caller owns tm_mq_work_t (≈ 2.2 MB; one per thread).
 * Depends on app/motion/skeleton.h, app/shadow/edgemap.h (image size), libm. */
#ifndef TM_DB_MANNEQUIN_H
#define TM_DB_MANNEQUIN_H

#include <stdint.h>

#include "shadow/edgemap.h"
#include "motion/skeleton.h"

#define TM_MQ_SS 2                              /* supersampling factor   */
#define TM_MQ_RES (TM_EDGE_SIZE * TM_MQ_SS)     /* 600                    */
#define TM_MQ_FILL 0.80f                        /* figure height / image  */
#define TM_MQ_MAX_PARTS 24
#define TM_MQ_STICK_PEN 2.0f                    /* stick lines, px        */
#define TM_MQ_STICK_HEAD 0.06f                  /* head radius / height   */

typedef struct {
    float depth[TM_MQ_RES * TM_MQ_RES];
    uint8_t id[TM_MQ_RES * TM_MQ_RES];
    uint8_t edge[TM_MQ_RES * TM_MQ_RES];
    uint8_t pen[TM_MQ_RES * TM_MQ_RES];
    int bx0, by0, bx1, by1;       /* samples the last render touched      */
} tm_mq_work_t;

/* The normalised 2D pose a render would draw, without rendering (cheap:
 * used to thin near-duplicate frames before the expensive work).
 * joints: [TM_JOINT_COUNT][3] metres, +Y up; body_h: the body height
 * measure (tm_skeleton_height) the part sizes scale with.  0 on success,
 * -1 for a degenerate pose. */
int tm_mq_pose(const float *joints, float body_h, float yaw_deg,
               float pose[TM_JOINT_COUNT][2]);

/* Renders the figure: grey[TM_EDGE_PIXELS], 255 = paper, dark edges; pose
 * as tm_mq_pose.  0 on success, -1 for a degenerate pose. */
int tm_mq_render(const float *joints, float body_h, float yaw_deg,
                 tm_mq_work_t *work, uint8_t *grey,
                 float pose[TM_JOINT_COUNT][2]);

/* The figure as a stick figure: grey[TM_EDGE_PIXELS], 255 = paper, dark
 * lines of TM_MQ_STICK_PEN px along the bones of pose and a head circle of
 * TM_MQ_STICK_HEAD body heights; pose as tm_mq_pose (the same pose and
 * frame as tm_mq_render).  0 on success, -1 for a degenerate pose. */
int tm_mq_render_stick(const float *joints, float body_h, float yaw_deg, uint8_t *grey,
                       float pose[TM_JOINT_COUNT][2]);

/* Which part the front-most sample at image pixel (x, y) of the last
 * render belongs to (0 = background), for tests. */
int tm_mq_part_at(const tm_mq_work_t *work, int x, int y);

/* Part ids (tm_mq_part_at); TM_MQ_PART_HEAD is the head ellipsoid. */
enum { TM_MQ_PART_NONE = 0, TM_MQ_PART_HEAD = 1 };

#endif
