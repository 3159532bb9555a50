/* motion_prep.c — turns canonical 3D motion into the 2D clips the moving pose
 * hint matches against (design §4.2, paper eq. 1–2 and Algorithm 1 use
 * root-centred 2D joints, bone lengths and the root's displacement).
 * Conventions are documented in motion_prep.h.  Offline code: malloc'd output,
 * freed by tm_clip2d_free.  Depends on skeleton.h, tm_config.h, libm. */
#include "motion_prep.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tm_config.h"
#include "tm_status.h"

TM_STATUS_TEXT_DEFINE(tm_motion_status_text, tm_motion_status_t,
                      TM_MOTION_STATUS_LIST)

int tm_motion3d_alloc(tm_motion3d_t *m, int n_frames)
{
    if (!m || n_frames < 1) return -1;
    memset(m, 0, sizeof *m);
    m->pos = calloc((size_t)n_frames * TM_JOINT_COUNT * 3, sizeof *m->pos);
    if (!m->pos) return -1;
    m->n_frames = n_frames;
    return 0;
}

void tm_motion3d_free(tm_motion3d_t *m)
{
    if (!m) return;
    free(m->pos);
    memset(m, 0, sizeof *m);
}

void tm_motion_params_default(tm_motion_params_t *p)
{
    p->fps = (float)TM_DEFAULT_FPS;
    p->n_views = TM_MOTION_DEFAULT_VIEWS;
    p->yaw0_deg = 0.0f;
}

void tm_motion_sample(const tm_motion3d_t *m, double t, float *out)
{
    const size_t stride = TM_JOINT_COUNT * 3;
    double s = t * (double)m->fps;
    int last = m->n_frames - 1;
    int i;
    double a;
    if (!(s > 0.0)) {
        i = 0, a = 0.0;
    } else if (s >= (double)last) {
        i = last, a = 0.0;
    } else {
        i = (int)floor(s);
        a = s - i;
        /* 12 fps from 120 fps lands on whole samples; do not let rounding
         * turn sample 10 into "9 plus 0.9999999". */
        if (a > 1.0 - 1e-6) i++, a = 0.0;
        else if (a < 1e-6) a = 0.0;
    }
    const float *p0 = m->pos + (size_t)i * stride;
    if (a == 0.0 || i >= last) {
        memcpy(out, p0, stride * sizeof *out);
        return;
    }
    const float *p1 = p0 + stride;
    for (size_t k = 0; k < stride; k++)
        out[k] = (float)((1.0 - a) * p0[k] + a * p1[k]);
}

void tm_motion_project(const float *pos3, float yaw_deg, float *out2)
{
    double th = yaw_deg * (M_PI / 180.0);
    float c = (float)cos(th), s = (float)sin(th);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        const float *p = pos3 + j * 3;
        out2[j * 2 + 0] = c * p[0] - s * p[2];
        out2[j * 2 + 1] = -p[1];
    }
}

float tm_motion_facing_yaw(const tm_motion3d_t *m, float t0, float t1)
{
    int i0 = (int)floor(t0 * m->fps), i1 = (int)ceil(t1 * m->fps);
    if (i0 < 0) i0 = 0;
    if (i1 > m->n_frames - 1) i1 = m->n_frames - 1;
    if (i1 < i0) i1 = i0;
    double fx = 0.0, fz = 0.0;
    for (int f = i0; f <= i1; f++) {
        const float *p = m->pos + (size_t)f * TM_JOINT_COUNT * 3;
        /* "across" points to the character's left; facing = across × up. */
        double ax = p[TM_JOINT_L_HIP * 3 + 0] - p[TM_JOINT_R_HIP * 3 + 0] +
                    p[TM_JOINT_L_SHOULDER * 3 + 0] - p[TM_JOINT_R_SHOULDER * 3 + 0];
        double az = p[TM_JOINT_L_HIP * 3 + 2] - p[TM_JOINT_R_HIP * 3 + 2] +
                    p[TM_JOINT_L_SHOULDER * 3 + 2] - p[TM_JOINT_R_SHOULDER * 3 + 2];
        fx += -az;
        fz += ax;
    }
    if (fx == 0.0 && fz == 0.0) return 0.0f;
    return (float)(atan2(fx, fz) * (180.0 / M_PI));
}

/* Largest displacement of a joint relative to the root between poses a and
 * b; *root gets the root's own displacement. */
static float pose_departure(const float *a, const float *b, float *root)
{
    float most = 0.0f, r2 = 0.0f;
    for (int c = 0; c < 3; c++) {
        float d = b[TM_JOINT_ROOT * 3 + c] - a[TM_JOINT_ROOT * 3 + c];
        r2 += d * d;
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        float d2 = 0.0f;
        for (int c = 0; c < 3; c++) {
            float d = (b[j * 3 + c] - b[TM_JOINT_ROOT * 3 + c]) -
                      (a[j * 3 + c] - a[TM_JOINT_ROOT * 3 + c]);
            d2 += d * d;
        }
        if (d2 > most) most = d2;
    }
    if (root) *root = sqrtf(r2);
    return sqrtf(most);
}

float tm_motion_lead_in(const tm_motion3d_t *m)
{
    if (!m || !m->pos || m->n_frames < 4 || !(m->fps > 0.0f)) return 0.0f;
    const size_t stride = TM_JOINT_COUNT * 3;
    const int half = m->n_frames / 2;
    int s = 0;
    while (s < TM_MOTION_LEAD_MAX_POSES && s + 2 < half) {
        const float *p = m->pos + (size_t)s * stride;
        float jump = pose_departure(p, p + stride, NULL);
        float next = pose_departure(p + stride, p + 2 * stride, NULL);
        if (!(jump > TM_MOTION_LEAD_JUMP &&
              jump > TM_MOTION_LEAD_JUMP_RATIO * next))
            break;
        s++;
    }
    const float *first = m->pos + (size_t)s * stride;
    int f = s + 1;
    for (; f < m->n_frames; f++) {
        float root, pose = pose_departure(first, m->pos + (size_t)f * stride,
                                          &root);
        if (pose > TM_MOTION_LEAD_STILL || root > TM_MOTION_LEAD_STILL) break;
    }
    int start = f - 1;          /* the last sample still in the first pose */
    if (f >= m->n_frames || start > half ||
        (start - s) < TM_MOTION_LEAD_MIN_STILL * m->fps)
        start = s;
    return (float)(start / (double)m->fps);
}

void tm_clip2d_free(tm_clip2d_t *clip)
{
    if (!clip) return;
    free(clip->joints);
    free(clip->root);
    memset(clip, 0, sizeof *clip);
}

static tm_motion_status_t motion_fail(char *err, size_t err_size,
                                      tm_motion_status_t st, const char *name,
                                      const char *msg, double a, double b)
{
    if (err && err_size)
        snprintf(err, err_size, "%s: %s (%.3f, %.3f)", name, msg, a, b);
    return st;
}

static float dist(const float *a, const float *b, int dim)
{
    float s = 0.0f;
    for (int i = 0; i < dim; i++) s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrtf(s);
}

tm_motion_status_t tm_motion_prepare(const tm_motion3d_t *src,
                                     const tm_clip_range_t *range,
                                     const tm_motion_params_t *params,
                                     tm_clip2d_t *out, char *err,
                                     size_t err_size)
{
    if (!out) return TM_MOTION_ERR_ARGUMENT;
    memset(out, 0, sizeof *out);
    tm_motion_params_t def;
    if (!params) {
        tm_motion_params_default(&def);
        params = &def;
    }
    const char *sname = src && src->name[0] ? src->name : "motion";
    if (!src || !src->pos || src->n_frames < 1 || !(src->fps > 0.0f) ||
        !(params->fps > 0.0f && params->fps <= 1000.0f) ||
        params->n_views < 1 || params->n_views > TM_MOTION_MAX_VIEWS)
        return motion_fail(err, err_size, TM_MOTION_ERR_ARGUMENT, sname,
                           "bad motion or parameters (fps, views)",
                           params->fps, params->n_views);
    double duration = (src->n_frames - 1) / (double)src->fps;
    double t0 = range ? range->t0 : 0.0;
    double t1 = range ? range->t1 : -1.0;
    if (t1 < 0.0 || t1 > duration) t1 = duration;
    if (!(t0 >= 0.0 && t0 <= t1))
        return motion_fail(err, err_size, TM_MOTION_ERR_RANGE, sname,
                           "time range is outside the motion", t0, t1);
    double nf = floor((t1 - t0) * params->fps + 1e-6) + 1.0;
    if (nf > TM_MOTION_MAX_FRAMES)
        return motion_fail(err, err_size, TM_MOTION_ERR_LIMIT, sname,
                           "clip has too many frames", nf,
                           TM_MOTION_MAX_FRAMES);
    int n = (int)nf;
    int nv = src->planar ? 1 : params->n_views;

    out->joints = malloc((size_t)n * nv * TM_JOINT_COUNT * 2 *
                         sizeof *out->joints);
    out->root = malloc((size_t)n * nv * 2 * sizeof *out->root);
    if (!out->joints || !out->root) {
        tm_clip2d_free(out);
        return motion_fail(err, err_size, TM_MOTION_ERR_NOMEM, sname,
                           "out of memory for frames x views", n, nv);
    }
    if (range && range->name && range->name[0])
        snprintf(out->name, sizeof out->name, "%s", range->name);
    else
        snprintf(out->name, sizeof out->name, "%.50s@%.1f", sname, t0);
    snprintf(out->label, sizeof out->label, "%s",
             range && range->label ? range->label : "");
    out->fps = params->fps;
    out->n_frames = n;
    out->n_views = nv;
    out->planar = src->planar;
    out->t0 = (float)t0;
    out->t1 = (float)(t0 + (n - 1) / (double)params->fps);
    for (int v = 0; v < nv; v++) {
        float yaw = src->planar ? 0.0f
                                : params->yaw0_deg + 360.0f * v / (float)nv;
        out->yaw_deg[v] = fmodf(yaw + 720.0f, 360.0f);
    }

    /* Alignment (motion_prep.h): facing +Z, root of frame 0 above the origin. */
    float phi = 0.0f, ox = 0.0f, oz = 0.0f;
    float pos[TM_JOINT_COUNT * 3], p2[TM_JOINT_COUNT * 2];
    float root0[TM_MOTION_MAX_VIEWS][2];
    if (!src->planar) {
        phi = -tm_motion_facing_yaw(src, (float)t0, (float)t1);
        tm_motion_sample(src, t0, pos);
        ox = pos[TM_JOINT_ROOT * 3 + 0];
        oz = pos[TM_JOINT_ROOT * 3 + 2];
    }
    float cphi = cosf(phi * (float)(M_PI / 180.0));
    float sphi = sinf(phi * (float)(M_PI / 180.0));
    double height = 0.0;
    double len3[TM_BONE_COUNT] = { 0 };
    double len2[TM_MOTION_MAX_VIEWS][TM_BONE_COUNT];
    memset(len2, 0, sizeof len2);
    for (int f = 0; f < n; f++) {
        tm_motion_sample(src, t0 + f / (double)params->fps, pos);
        if (!src->planar)
            for (int j = 0; j < TM_JOINT_COUNT; j++) {
                float x = pos[j * 3] - ox, z = pos[j * 3 + 2] - oz;
                pos[j * 3 + 0] = cphi * x + sphi * z;  /* about +Y by phi */
                pos[j * 3 + 2] = -sphi * x + cphi * z;
            }
        height += tm_skeleton_height(pos, 3);
        for (int b = 0; b < TM_BONE_COUNT; b++)
            len3[b] += dist(pos + tm_skeleton_bones[b].child * 3,
                            pos + tm_skeleton_bones[b].parent * 3, 3);
        for (int v = 0; v < nv; v++) {
            tm_motion_project(pos, out->yaw_deg[v], p2);
            const float rx = p2[TM_JOINT_ROOT * 2], ry = p2[TM_JOINT_ROOT * 2 + 1];
            if (f == 0) root0[v][0] = rx, root0[v][1] = ry;
            float *r = out->root + ((size_t)f * nv + v) * 2;
            r[0] = rx - root0[v][0];
            r[1] = ry - root0[v][1];
            float *dst = tm_clip2d_joints(out, f, v);
            for (int j = 0; j < TM_JOINT_COUNT; j++) {
                dst[j * 2 + 0] = p2[j * 2 + 0] - rx;
                dst[j * 2 + 1] = p2[j * 2 + 1] - ry;
            }
            for (int b = 0; b < TM_BONE_COUNT; b++)
                len2[v][b] += dist(dst + tm_skeleton_bones[b].child * 2,
                                   dst + tm_skeleton_bones[b].parent * 2, 2);
        }
    }
    out->height = (float)(height / n);
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        out->bone_len3d[b] = (float)(len3[b] / n);
        for (int v = 0; v < nv; v++)
            out->bone_len2d[v][b] = (float)(len2[v][b] / n);
    }
    return TM_MOTION_OK;
}

tm_motion_status_t tm_clip2d_mirror(const tm_clip2d_t *src, tm_clip2d_t *dst)
{
    if (!src || !dst || src == dst || !src->joints || !src->root)
        return TM_MOTION_ERR_ARGUMENT;
    *dst = *src;
    size_t nj = (size_t)src->n_frames * src->n_views * TM_JOINT_COUNT * 2;
    size_t nr = (size_t)src->n_frames * src->n_views * 2;
    dst->joints = malloc(nj * sizeof *dst->joints);
    dst->root = malloc(nr * sizeof *dst->root);
    if (!dst->joints || !dst->root) {
        free(dst->joints);
        free(dst->root);
        memset(dst, 0, sizeof *dst);
        return TM_MOTION_ERR_NOMEM;
    }
    dst->mirrored = !src->mirrored;
    /* Name: "<name>~m", keeping the suffix even when the name is long. */
    size_t len = strlen(src->name);
    if (len > sizeof dst->name - 3) len = sizeof dst->name - 3;
    memcpy(dst->name, src->name, len);
    memcpy(dst->name + len, "~m", 3);
    for (int v = 0; v < src->n_views; v++) {
        dst->yaw_deg[v] = fmodf(360.0f - src->yaw_deg[v], 360.0f);
        for (int b = 0; b < TM_BONE_COUNT; b++) {
            int mb = tm_skeleton_joint_mirror(tm_skeleton_bones[b].child) - 1;
            dst->bone_len2d[v][b] = src->bone_len2d[v][mb];
        }
    }
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int mb = tm_skeleton_joint_mirror(tm_skeleton_bones[b].child) - 1;
        dst->bone_len3d[b] = src->bone_len3d[mb];
    }
    for (int f = 0; f < src->n_frames; f++)
        for (int v = 0; v < src->n_views; v++) {
            const float *s = tm_clip2d_joints(src, f, v);
            float *d = tm_clip2d_joints(dst, f, v);
            for (int j = 0; j < TM_JOINT_COUNT; j++) {
                int mj = tm_skeleton_joint_mirror((tm_joint_t)j);
                d[j * 2 + 0] = -s[mj * 2 + 0];
                d[j * 2 + 1] = s[mj * 2 + 1];
            }
            size_t r = ((size_t)f * src->n_views + v) * 2;
            dst->root[r + 0] = -src->root[r + 0];
            dst->root[r + 1] = src->root[r + 1];
        }
    return TM_MOTION_OK;
}

void tm_clip2d_root_step(const tm_clip2d_t *c, int f, int v, float out[2])
{
    out[0] = out[1] = 0.0f;
    if (!c || f < 0 || f + 1 >= c->n_frames || v < 0 || v >= c->n_views)
        return;
    const float *a = c->root + ((size_t)f * c->n_views + v) * 2;
    const float *b = a + (size_t)c->n_views * 2;
    out[0] = b[0] - a[0];
    out[1] = b[1] - a[1];
}
