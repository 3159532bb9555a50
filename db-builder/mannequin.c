/* mannequin.c — see mannequin.h.  Capsule/ellipsoid body, orthographic
 * depth-buffer rasteriser, id/depth-jump edges, 2× box-filtered output. */
#include "mannequin.h"

#include <math.h>
#include <string.h>

typedef enum { PART_CAPSULE, PART_ELLIPSOID } part_kind_t;

/* A part in view space (x right, y down, d toward the viewer). */
typedef struct {
    part_kind_t kind;
    float a[3], b[3], r;          /* capsule: segment a–b, radius r        */
    float c[3], m[3][3];          /* ellipsoid: centre, quadric Σ u uᵀ/r²  */
    float ax[3][3], rad[3];       /* ellipsoid axes and radii (for scale)  */
    float x0, y0, x1, y1;         /* exact screen box                      */
    int id;
} part_t;

typedef struct {
    part_t p[TM_MQ_MAX_PARTS];
    int n;
} body_t;

/* ---- small vector helpers ------------------------------------------------ */
static void v_sub(const float *a, const float *b, float *o) { o[0] = a[0] - b[0]; o[1] = a[1] - b[1]; o[2] = a[2] - b[2]; }
static float v_dot(const float *a, const float *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void v_cross(const float *a, const float *b, float *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
static float v_norm(float *a)
{
    float l = sqrtf(v_dot(a, a));
    if (l > 1e-9f) { a[0] /= l; a[1] /= l; a[2] /= l; }
    return l;
}
static void v_lerp(const float *a, const float *b, float t, float *o)
{
    for (int k = 0; k < 3; k++) o[k] = a[k] + (b[k] - a[k]) * t;
}
static void v_axpy(const float *a, float s, const float *d, float *o)
{
    for (int k = 0; k < 3; k++) o[k] = a[k] + s * d[k];
}

/* ---- body construction (view space) ------------------------------------- */

static void body_capsule(body_t *b, int id, const float *p, const float *q, float r)
{
    if (b->n == TM_MQ_MAX_PARTS) return;
    part_t *t = &b->p[b->n++];
    memset(t, 0, sizeof *t);
    t->kind = PART_CAPSULE;
    memcpy(t->a, p, sizeof t->a);
    memcpy(t->b, q, sizeof t->b);
    t->r = r;
    t->id = id;
}

/* Ellipsoid from a centre, a main axis direction `up` and a hint for the
 * second axis `side` (orthogonalised), radii along up, side, and their
 * cross product. */
static void body_ellipsoid(body_t *b, int id, const float *c, const float *up_in,
                           const float *side_in, float r_up, float r_side, float r_depth)
{
    if (b->n == TM_MQ_MAX_PARTS) return;
    float up[3], side[3], fwd[3];
    memcpy(up, up_in, sizeof up);
    if (v_norm(up) < 1e-9f) { up[0] = 0; up[1] = -1; up[2] = 0; }
    memcpy(side, side_in, sizeof side);
    v_axpy(side, -v_dot(side, up), up, side);
    if (v_norm(side) < 1e-6f) {
        float alt[3] = { 1, 0, 0 };
        if (fabsf(up[0]) > 0.9f) alt[0] = 0, alt[2] = 1;
        v_axpy(alt, -v_dot(alt, up), up, side);
        v_norm(side);
    }
    v_cross(up, side, fwd);
    part_t *t = &b->p[b->n++];
    memset(t, 0, sizeof *t);
    t->kind = PART_ELLIPSOID;
    memcpy(t->c, c, sizeof t->c);
    memcpy(t->ax[0], up, sizeof up);
    memcpy(t->ax[1], side, sizeof side);
    memcpy(t->ax[2], fwd, sizeof fwd);
    t->rad[0] = r_up;
    t->rad[1] = r_side;
    t->rad[2] = r_depth;
    t->id = id;
}

/* Quadric matrix and exact screen box of every part. */
static void body_finish(body_t *b)
{
    for (int i = 0; i < b->n; i++) {
        part_t *t = &b->p[i];
        if (t->kind == PART_CAPSULE) {
            t->x0 = fminf(t->a[0], t->b[0]) - t->r;
            t->x1 = fmaxf(t->a[0], t->b[0]) + t->r;
            t->y0 = fminf(t->a[1], t->b[1]) - t->r;
            t->y1 = fmaxf(t->a[1], t->b[1]) + t->r;
            continue;
        }
        memset(t->m, 0, sizeof t->m);
        float ex = 0, ey = 0;
        for (int k = 0; k < 3; k++) {
            float inv = 1.0f / (t->rad[k] * t->rad[k]);
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) t->m[r][c] += t->ax[k][r] * t->ax[k][c] * inv;
            ex += t->rad[k] * t->rad[k] * t->ax[k][0] * t->ax[k][0];
            ey += t->rad[k] * t->rad[k] * t->ax[k][1] * t->ax[k][1];
        }
        ex = sqrtf(ex), ey = sqrtf(ey);
        t->x0 = t->c[0] - ex, t->x1 = t->c[0] + ex;
        t->y0 = t->c[1] - ey, t->y1 = t->c[1] + ey;
    }
}

/* Everything scaled by s about the origin, then moved by (tx, ty). */
static void body_transform(body_t *b, float s, float tx, float ty)
{
    for (int i = 0; i < b->n; i++) {
        part_t *t = &b->p[i];
        float *pts[3] = { t->a, t->b, t->c };
        for (int k = 0; k < 3; k++) {
            pts[k][0] = pts[k][0] * s + tx;
            pts[k][1] = pts[k][1] * s + ty;
            pts[k][2] *= s;
        }
        t->r *= s;
        for (int k = 0; k < 3; k++) t->rad[k] *= s;
    }
    body_finish(b);
}

static void view_project(const float *w, float cy, float sy, float *o)
{
    o[0] = w[0] * cy - w[2] * sy;
    o[1] = -w[1];
    o[2] = w[0] * sy + w[2] * cy;
}

/* Builds the mannequin for one pose (world joints, metres) in view space
 * (metres), and the projected joints. */
static int body_build(const float *joints, float body_h, float yaw_deg, body_t *b,
                      float vj[TM_JOINT_COUNT][3])
{
    float H = body_h;
    if (!(H > 0.05f) || !isfinite(H)) H = tm_skeleton_height(joints, 3);
    if (!(H > 0.05f) || !isfinite(H)) return -1;
    float th = yaw_deg * (float)(M_PI / 180.0);
    float cy = cosf(th), sy = sinf(th);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (!isfinite(joints[j * 3]) || !isfinite(joints[j * 3 + 1]) || !isfinite(joints[j * 3 + 2])) return -1;
        view_project(joints + j * 3, cy, sy, vj[j]);
    }
    /* Body directions in world space, then projected. */
    const float *J = joints;
    float up_w[3] = { 0, 1, 0 }, left_w[3], fwd_w[3];
    v_sub(J + TM_JOINT_L_HIP * 3, J + TM_JOINT_R_HIP * 3, left_w);
    v_cross(left_w, up_w, fwd_w);            /* left × up = forward (motion_prep.h) */
    fwd_w[1] = 0;
    if (v_norm(fwd_w) < 1e-6f) { fwd_w[0] = 0; fwd_w[1] = 0; fwd_w[2] = 1; }
    float fwd[3], tmp[3];
    view_project(fwd_w, cy, sy, fwd);

    b->n = 0;
    int id = 1;
    /* head (TM_MQ_PART_HEAD = 1): along neck→head */
    float neck_up[3], sh_line[3], hip_line[3];
    v_sub(vj[TM_JOINT_HEAD], vj[TM_JOINT_NECK], neck_up);
    v_sub(vj[TM_JOINT_L_SHOULDER], vj[TM_JOINT_R_SHOULDER], sh_line);
    v_sub(vj[TM_JOINT_L_HIP], vj[TM_JOINT_R_HIP], hip_line);
    body_ellipsoid(b, id++, vj[TM_JOINT_HEAD], neck_up, sh_line, 0.068f * H, 0.050f * H, 0.058f * H);
    /* neck */
    v_lerp(vj[TM_JOINT_NECK], vj[TM_JOINT_HEAD], 0.45f, tmp);
    body_capsule(b, id++, vj[TM_JOINT_NECK], tmp, 0.030f * H);
    /* chest: an ellipsoid over the upper trunk, oriented by the shoulders */
    float trunk[3], chest_c[3];
    v_sub(vj[TM_JOINT_NECK], vj[TM_JOINT_ROOT], trunk);
    float trunk_len = sqrtf(v_dot(trunk, trunk));
    v_lerp(vj[TM_JOINT_ROOT], vj[TM_JOINT_NECK], 0.66f, chest_c);
    body_ellipsoid(b, id++, chest_c, trunk, sh_line, fmaxf(0.40f * trunk_len, 0.08f * H), 0.100f * H, 0.068f * H);
    /* waist */
    float waist_top[3];
    v_lerp(vj[TM_JOINT_ROOT], vj[TM_JOINT_NECK], 0.55f, waist_top);
    body_capsule(b, id++, vj[TM_JOINT_ROOT], waist_top, 0.072f * H);
    /* pelvis: oriented by the hip line */
    float pelvis_c[3];
    v_lerp(vj[TM_JOINT_ROOT], vj[TM_JOINT_NECK], -0.08f, pelvis_c);
    body_ellipsoid(b, id++, pelvis_c, hip_line, trunk, 0.100f * H, 0.070f * H, 0.072f * H);
    /* arms and legs, left then right */
    static const int arm[2][3] = {
        { TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW, TM_JOINT_L_WRIST },
        { TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW, TM_JOINT_R_WRIST },
    };
    static const int leg[2][3] = {
        { TM_JOINT_L_HIP, TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE },
        { TM_JOINT_R_HIP, TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE },
    };
    for (int s = 0; s < 2; s++) {
        const float *sh = vj[arm[s][0]], *el = vj[arm[s][1]], *wr = vj[arm[s][2]];
        body_capsule(b, id++, sh, sh, 0.040f * H);          /* deltoid */
        body_capsule(b, id++, sh, el, 0.031f * H);
        body_capsule(b, id++, el, wr, 0.026f * H);
        float fa[3], hand_c[3];
        v_sub(wr, el, fa);
        v_norm(fa);
        v_axpy(wr, 0.045f * H, fa, hand_c);
        body_ellipsoid(b, id++, hand_c, fa, sh_line, 0.050f * H, 0.026f * H, 0.016f * H);
    }
    for (int s = 0; s < 2; s++) {
        const float *hp = vj[leg[s][0]], *kn = vj[leg[s][1]], *an = vj[leg[s][2]];
        body_capsule(b, id++, hp, kn, 0.050f * H);
        body_capsule(b, id++, kn, an, 0.036f * H);
        /* foot: forward, perpendicular to the shin, a little down */
        float shin[3], fd[3], toe[3];
        v_sub(an, kn, shin);
        v_norm(shin);
        memcpy(fd, fwd, sizeof fd);
        v_axpy(fd, -v_dot(fd, shin), shin, fd);
        if (v_norm(fd) < 1e-6f) memcpy(fd, fwd, sizeof fd);
        v_axpy(an, 0.11f * H, fd, toe);
        v_axpy(toe, 0.025f * H, shin, toe);
        body_capsule(b, id++, an, toe, 0.026f * H);
    }
    body_finish(b);
    return 0;
}

/* Scale and offset that normalise the body box into the image. */
static int body_fit(const body_t *b, float *s, float *tx, float *ty)
{
    float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (int i = 0; i < b->n; i++) {
        x0 = fminf(x0, b->p[i].x0), x1 = fmaxf(x1, b->p[i].x1);
        y0 = fminf(y0, b->p[i].y0), y1 = fmaxf(y1, b->p[i].y1);
    }
    float w = x1 - x0, h = y1 - y0;
    if (!(h > 1e-6f) || !(w > 1e-6f)) return -1;
    float sc = TM_MQ_FILL * TM_EDGE_SIZE / h;
    if (w * sc > 0.90f * TM_EDGE_SIZE) sc = 0.90f * TM_EDGE_SIZE / w;
    *s = sc;
    *tx = 0.5f * TM_EDGE_SIZE - 0.5f * (x0 + x1) * sc;
    *ty = 0.5f * TM_EDGE_SIZE - 0.5f * (y0 + y1) * sc;
    return 0;
}

static int pose_normalised(const float *joints, float body_h, float yaw_deg, body_t *b,
                           float pose[TM_JOINT_COUNT][2], float *scale)
{
    float vj[TM_JOINT_COUNT][3], s, tx, ty;
    if (body_build(joints, body_h, yaw_deg, b, vj) || body_fit(b, &s, &tx, &ty)) return -1;
    if (scale) *scale = s;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        pose[j][0] = vj[j][0] * s + tx;
        pose[j][1] = vj[j][1] * s + ty;
    }
    body_transform(b, s, tx, ty);
    return 0;
}

int tm_mq_pose(const float *joints, float body_h, float yaw_deg, float pose[TM_JOINT_COUNT][2])
{
    body_t b;
    return pose_normalised(joints, body_h, yaw_deg, &b, pose, NULL);
}

/* ---- rasteriser ---------------------------------------------------------- */

/* Front depth of part t along the view ray through (x, y); -INF: miss. */
static float sphere_front(const float *c, float r, float x, float y)
{
    float dx = x - c[0], dy = y - c[1], q = r * r - dx * dx - dy * dy;
    return q >= 0 ? c[2] + sqrtf(q) : -INFINITY;
}

static float part_front(const part_t *t, float x, float y)
{
    if (t->kind == PART_ELLIPSOID) {
        float w0[3] = { x - t->c[0], y - t->c[1], -t->c[2] };
        float A = t->m[2][2];
        float mw[3];
        for (int r = 0; r < 3; r++) mw[r] = t->m[r][0] * w0[0] + t->m[r][1] * w0[1] + t->m[r][2] * w0[2];
        float B = 2.0f * mw[2], C = v_dot(w0, mw) - 1.0f;
        float disc = B * B - 4.0f * A * C;
        return disc >= 0 ? (-B + sqrtf(disc)) / (2.0f * A) : -INFINITY;
    }
    /* cheap 2D test first: most samples of a slanted limb's box miss it */
    {
        float dx = t->b[0] - t->a[0], dy = t->b[1] - t->a[1];
        float px = x - t->a[0], py = y - t->a[1];
        float l2 = dx * dx + dy * dy;
        float u = l2 > 0 ? (px * dx + py * dy) / l2 : 0.0f;
        u = u < 0 ? 0 : u > 1 ? 1 : u;
        float ex = px - u * dx, ey = py - u * dy;
        if (ex * ex + ey * ey > t->r * t->r) return -INFINITY;
    }
    /* capsule = two spheres ∪ a finite cylinder: the front of a union is
     * the largest front depth of its pieces */
    float d = fmaxf(sphere_front(t->a, t->r, x, y), sphere_front(t->b, t->r, x, y));
    float u[3];
    v_sub(t->b, t->a, u);
    float L = v_norm(u);
    if (L < 1e-6f) return d;
    float A = 1.0f - u[2] * u[2];
    if (A < 1e-6f) return d;                 /* axis along the view: caps only */
    float w0[3] = { x - t->a[0], y - t->a[1], -t->a[2] };
    float wu = v_dot(w0, u);
    float B = 2.0f * (w0[2] - wu * u[2]);
    float C = v_dot(w0, w0) - wu * wu - t->r * t->r;
    float disc = B * B - 4.0f * A * C;
    if (disc < 0) return d;
    float dc = (-B + sqrtf(disc)) / (2.0f * A);
    float ax = wu + dc * u[2];
    if (ax >= 0 && ax <= L && dc > d) d = dc;
    return d;
}

/* The samples the figure can touch: the union of the parts' boxes plus a
 * margin for the widened lines; everything outside stays paper. */
static void body_sample_box(const body_t *b, tm_mq_work_t *w)
{
    float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (int i = 0; i < b->n; i++) {
        x0 = fminf(x0, b->p[i].x0), x1 = fmaxf(x1, b->p[i].x1);
        y0 = fminf(y0, b->p[i].y0), y1 = fmaxf(y1, b->p[i].y1);
    }
    int m = 4;
    w->bx0 = (int)floorf(x0 * TM_MQ_SS) - m, w->bx1 = (int)ceilf(x1 * TM_MQ_SS) + m;
    w->by0 = (int)floorf(y0 * TM_MQ_SS) - m, w->by1 = (int)ceilf(y1 * TM_MQ_SS) + m;
    /* whole output pixels, inside the image */
    w->bx0 = w->bx0 < 0 ? 0 : w->bx0 & ~(TM_MQ_SS - 1);
    w->by0 = w->by0 < 0 ? 0 : w->by0 & ~(TM_MQ_SS - 1);
    w->bx1 = w->bx1 > TM_MQ_RES ? TM_MQ_RES : (w->bx1 + TM_MQ_SS - 1) / TM_MQ_SS * TM_MQ_SS;
    w->by1 = w->by1 > TM_MQ_RES ? TM_MQ_RES : (w->by1 + TM_MQ_SS - 1) / TM_MQ_SS * TM_MQ_SS;
}

static void body_raster(const body_t *b, tm_mq_work_t *w)
{
    for (int y = w->by0; y < w->by1; y++)
        for (int x = w->bx0; x < w->bx1; x++) {
            w->depth[y * TM_MQ_RES + x] = -INFINITY;
            w->id[y * TM_MQ_RES + x] = 0;
            w->edge[y * TM_MQ_RES + x] = 0;
        }
    const float inv = 1.0f / TM_MQ_SS;
    for (int i = 0; i < b->n; i++) {
        const part_t *t = &b->p[i];
        int x0 = (int)floorf(t->x0 * TM_MQ_SS), x1 = (int)ceilf(t->x1 * TM_MQ_SS);
        int y0 = (int)floorf(t->y0 * TM_MQ_SS), y1 = (int)ceilf(t->y1 * TM_MQ_SS);
        if (x0 < w->bx0) x0 = w->bx0;
        if (y0 < w->by0) y0 = w->by0;
        if (x1 > w->bx1) x1 = w->bx1;
        if (y1 > w->by1) y1 = w->by1;
        for (int y = y0; y < y1; y++) {
            float fy = ((float)y + 0.5f) * inv;
            for (int x = x0; x < x1; x++) {
                float d = part_front(t, ((float)x + 0.5f) * inv, fy);
                int k = y * TM_MQ_RES + x;
                if (d > w->depth[k]) {
                    w->depth[k] = d;
                    w->id[k] = (uint8_t)t->id;
                }
            }
        }
    }
}

/* Edge strength between two neighbouring samples: 2 silhouette, 1 an
 * occlusion contour, 0 none.  jump: the depth step (image pixels) that
 * separates an overlap from parts that merely meet. */
static int edge_between(const tm_mq_work_t *w, int k, int l, float jump)
{
    int a = w->id[k], b = w->id[l];
    if (a == b) return 0;
    if (!a || !b) return 2;
    return fabsf(w->depth[k] - w->depth[l]) > jump ? 1 : 0;
}

static void edge_mark(tm_mq_work_t *w, int k, int l, int e)
{
    /* both sides, so the line is centred on the boundary; contours inside
     * the figure a little lighter than the outline, as an artist draws */
    uint8_t v = e == 2 ? 255 : 200;
    if (w->edge[k] < v) w->edge[k] = v;
    if (w->edge[l] < v) w->edge[l] = v;
}

int tm_mq_render(const float *joints, float body_h, float yaw_deg, tm_mq_work_t *w,
                 uint8_t *grey, float pose[TM_JOINT_COUNT][2])
{
    body_t b;
    if (pose_normalised(joints, body_h, yaw_deg, &b, pose, NULL)) return -1;
    body_sample_box(&b, w);
    body_raster(&b, w);
    /* depth jump threshold, image pixels: about half a forearm's radius */
    const float jump = 0.0125f * TM_MQ_FILL * TM_EDGE_SIZE;
    for (int y = w->by0; y < w->by1; y++)
        for (int x = w->bx0; x < w->bx1; x++) {
            int k = y * TM_MQ_RES + x, e;
            if (x + 1 < w->bx1 && (e = edge_between(w, k, k + 1, jump))) edge_mark(w, k, k + 1, e);
            if (y + 1 < w->by1 && (e = edge_between(w, k, k + TM_MQ_RES, jump))) edge_mark(w, k, k + TM_MQ_RES, e);
        }
    /* a soft pen: each edge sample inks itself fully and its neighbours a
     * little less (lines ~2 px at the output size, like the authors' edge
     * images; splatted, since edge samples are few), then a 2×2 box filter
     * down to 300×300 */
    for (int y = w->by0; y < w->by1; y++)
        memset(w->pen + y * TM_MQ_RES + w->bx0, 0, (size_t)(w->bx1 - w->bx0));
    for (int y = w->by0; y < w->by1; y++)
        for (int x = w->bx0; x < w->bx1; x++) {
            int v = w->edge[y * TM_MQ_RES + x];
            if (!v) continue;
            const int side = v * 7 / 10, diag = v / 2;
            for (int dy = -1; dy <= 1; dy++) {
                int yy = y + dy;
                if (yy < w->by0 || yy >= w->by1) continue;
                for (int dx = -1; dx <= 1; dx++) {
                    int xx = x + dx;
                    if (xx < w->bx0 || xx >= w->bx1) continue;
                    int val = !dx && !dy ? v : dx && dy ? diag : side;
                    uint8_t *p = &w->pen[yy * TM_MQ_RES + xx];
                    if (*p < val) *p = (uint8_t)val;
                }
            }
        }
    memset(grey, 255, TM_EDGE_PIXELS);
    for (int y = w->by0 / TM_MQ_SS; y < w->by1 / TM_MQ_SS; y++)
        for (int x = w->bx0 / TM_MQ_SS; x < w->bx1 / TM_MQ_SS; x++) {
            const uint8_t *p = &w->pen[(y * TM_MQ_SS) * TM_MQ_RES + x * TM_MQ_SS];
            int sum = p[0] + p[1] + p[TM_MQ_RES] + p[TM_MQ_RES + 1];
            grey[y * TM_EDGE_SIZE + x] = (uint8_t)(255 - sum / (TM_MQ_SS * TM_MQ_SS));
        }
    return 0;
}

/* ---- stick figures ----------------------------------------------------- */

/* Darkens grey (255 = paper) along the segment a–b with an anti-aliased
 * pen of width TM_MQ_STICK_PEN: coverage falls off linearly over the last
 * pixel, and a pixel keeps its darkest coverage. */
static void stick_segment(uint8_t *grey, const float a[2], const float b[2])
{
    const float r = 0.5f * TM_MQ_STICK_PEN;
    int x0 = (int)floorf(fminf(a[0], b[0]) - r - 1), x1 = (int)ceilf(fmaxf(a[0], b[0]) + r + 1);
    int y0 = (int)floorf(fminf(a[1], b[1]) - r - 1), y1 = (int)ceilf(fmaxf(a[1], b[1]) + r + 1);
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > TM_EDGE_SIZE) x1 = TM_EDGE_SIZE;
    if (y1 > TM_EDGE_SIZE) y1 = TM_EDGE_SIZE;
    float dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            float px = (float)x + 0.5f - a[0], py = (float)y + 0.5f - a[1];
            float u = l2 > 0 ? (px * dx + py * dy) / l2 : 0.0f;
            u = u < 0 ? 0 : u > 1 ? 1 : u;
            float d = hypotf(px - u * dx, py - u * dy), cov = r + 0.5f - d;
            if (cov <= 0) continue;
            int v = 255 - (int)(255.0f * (cov > 1 ? 1 : cov) + 0.5f);
            uint8_t *g = &grey[y * TM_EDGE_SIZE + x];
            if (v < *g) *g = (uint8_t)v;
        }
}

int tm_mq_render_stick(const float *joints, float body_h, float yaw_deg, uint8_t *grey,
                       float pose[TM_JOINT_COUNT][2])
{
    body_t b;
    float s;
    if (pose_normalised(joints, body_h, yaw_deg, &b, pose, &s)) return -1;
    memset(grey, 255, TM_EDGE_PIXELS);
    const float *head = pose[TM_JOINT_HEAD], *neck = pose[TM_JOINT_NECK];
    const float rad = TM_MQ_STICK_HEAD * body_h * s;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        const float *c = pose[tm_skeleton_bones[i].child], *p = pose[tm_skeleton_bones[i].parent];
        if (tm_skeleton_bones[i].child != TM_JOINT_HEAD) { stick_segment(grey, p, c); continue; }
        /* the neck stops at the head circle */
        float dx = head[0] - neck[0], dy = head[1] - neck[1], l = hypotf(dx, dy);
        if (l > rad) {
            float e[2] = { head[0] - dx * rad / l, head[1] - dy * rad / l };
            stick_segment(grey, neck, e);
        }
    }
    /* the head circle as a polygon of short segments */
    const int n = 32;
    for (int k = 0; k < n; k++) {
        float a0 = 6.2831853f * (float)k / n, a1 = 6.2831853f * (float)(k + 1) / n;
        float p0[2] = { head[0] + rad * cosf(a0), head[1] + rad * sinf(a0) };
        float p1[2] = { head[0] + rad * cosf(a1), head[1] + rad * sinf(a1) };
        stick_segment(grey, p0, p1);
    }
    return 0;
}

int tm_mq_part_at(const tm_mq_work_t *w, int x, int y)
{
    if (x < 0 || y < 0 || x >= TM_EDGE_SIZE || y >= TM_EDGE_SIZE) return 0;
    int X = x * TM_MQ_SS + TM_MQ_SS / 2, Y = y * TM_MQ_SS + TM_MQ_SS / 2;
    if (X < w->bx0 || X >= w->bx1 || Y < w->by0 || Y >= w->by1) return 0;
    return w->id[(y * TM_MQ_SS + TM_MQ_SS / 2) * TM_MQ_RES + x * TM_MQ_SS + TM_MQ_SS / 2];
}
