/* tm3d.c — the TraceMove authors' planar ".3d" format (bvh.h): one frame a
 * line of 26 nodes × (x y z), already projected to 2D, mapped onto the
 * canonical joints and scaled to TM_MOTION_NOMINAL_HEIGHT.
 *
 * Offline code: allocates the output (tm_motion3d_free releases it).
 * Depends on bvh_internal.h, motion_prep.h, skeleton.h, libc, libm. */
#include "bvh_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the authors' planar ".3d" format ------------------------------------ */

/* 0-based node per canonical joint (see bvh.h); the head is the midpoint of
 * nodes 5 and 6 (head joint and head top), as for BVH files. */
static const int tm3d_node[TM_JOINT_COUNT] = {
    [TM_JOINT_ROOT] = 0,        [TM_JOINT_SPINE] = 2,
    [TM_JOINT_NECK] = 3,        [TM_JOINT_HEAD] = 4,
    [TM_JOINT_L_SHOULDER] = 7,  [TM_JOINT_L_ELBOW] = 8,
    [TM_JOINT_L_WRIST] = 9,     [TM_JOINT_R_SHOULDER] = 12,
    [TM_JOINT_R_ELBOW] = 13,    [TM_JOINT_R_WRIST] = 14,
    [TM_JOINT_L_HIP] = 16,      [TM_JOINT_L_KNEE] = 17,
    [TM_JOINT_L_ANKLE] = 18,    [TM_JOINT_R_HIP] = 21,
    [TM_JOINT_R_KNEE] = 22,     [TM_JOINT_R_ANKLE] = 23,
};
#define TM3D_HEAD_TOP 5

tm_bvh_status_t tm_tm3d_parse(const char *data, size_t size, const char *name,
                              float fps, tm_motion3d_t *out, char *err,
                              size_t err_size)
{
    if (!name) name = "3d";
    if (!out || (!data && size))
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                           "no buffer to parse");
    memset(out, 0, sizeof *out);
    if (err && err_size) err[0] = '\0';
    if (!(fps > 0.0f && fps <= 10000.0f)) fps = TM_TM3D_DEFAULT_FPS;
    tm_bvh_status_t st = tm_bvh_check_lines(data, size, name, err, err_size);
    if (st) return st;

    /* Count the non-blank lines first so the array is allocated once. */
    long n_lines = 0;
    int blank = 1;
    for (size_t i = 0; i < size; i++) {
        if (data[i] == '\n') {
            if (!blank) n_lines++;
            blank = 1;
        } else if (!tm_bvh_is_space(data[i])) {
            blank = 0;
        }
    }
    if (!blank) n_lines++;
    if (n_lines == 0)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_TRUNCATED, name, 1,
                           "no frames in the file");
    if (n_lines > TM_BVH_MAX_FRAMES)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_LIMIT, name, 0,
                           "%ld frames is above the limit of %d", n_lines,
                           TM_BVH_MAX_FRAMES);
    if (tm_motion3d_alloc(out, (int)n_lines))
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");

    tm_bvh_lexer_t lx = { data, data + size, 1, name, err, err_size };
    const int want = TM_TM3D_NODES * 3;
    float node[TM_TM3D_NODES * 3];
    double up = 0.0;
    for (long f = 0; f < n_lines; f++) {
        tm_bvh_skip_space(&lx, 0);
        int line = lx.line, count = 0;
        for (;;) {
            tm_bvh_skip_space(&lx, 1);
            if (lx.p >= lx.end || *lx.p == '\n') break;
            tm_bvh_token_t t;
            char show[32];
            tm_bvh_next_token(&lx, &t);
            double v;
            int r = tm_bvh_tok_number(&t, &v);
            if (r) {
                st = tm_bvh_fail(err, err_size, TM_BVH_ERR_VALUE, name, line,
                                 "frame %ld value %d '%s' %s", f,
                                 count + 1, tm_bvh_tok_show(&t, show, sizeof show),
                                 r == -3 ? "is out of range (beyond ±1e30)"
                                 : r == -2 ? "is not a finite number" : "is not a number");
                goto fail;
            }
            if (count < want) node[count] = (float)v;
            count++;
        }
        if (count != want) {
            st = tm_bvh_fail(err, err_size, TM_BVH_ERR_COUNT, name, line,
                             "frame %ld has %d values, expected %d (26 joints x 3)",
                             f, count, want);
            goto fail;
        }
        float *p = out->pos + (size_t)f * TM_JOINT_COUNT * 3;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            const float *q = node + tm3d_node[j] * 3;
            p[j * 3 + 0] = q[0];
            p[j * 3 + 1] = q[1];
            p[j * 3 + 2] = 0.0f; /* the files' z is projection noise */
        }
        const float *top = node + TM3D_HEAD_TOP * 3;
        p[TM_JOINT_HEAD * 3 + 0] = 0.5f * (p[TM_JOINT_HEAD * 3 + 0] + top[0]);
        p[TM_JOINT_HEAD * 3 + 1] = 0.5f * (p[TM_JOINT_HEAD * 3 + 1] + top[1]);
        up += p[TM_JOINT_HEAD * 3 + 1] -
              0.5 * (p[TM_JOINT_L_ANKLE * 3 + 1] + p[TM_JOINT_R_ANKLE * 3 + 1]);
    }
    /* Scale: the files are in canvas units; use a nominal stature.  Sign:
     * our 3D convention is +Y up, so flip when the head is at lower y. */
    double hsum = 0.0;
    for (long f = 0; f < n_lines; f++)
        hsum += tm_skeleton_height(out->pos + (size_t)f * TM_JOINT_COUNT * 3, 3);
    double raw = hsum / (double)n_lines;
    if (!(raw > 1e-6) || !isfinite(raw)) {
        st = tm_bvh_fail(err, err_size, TM_BVH_ERR_VALUE, name, 0,
                         "the figure has no size (all joints at one point)");
        goto fail;
    }
    float scale = (float)(TM_MOTION_NOMINAL_HEIGHT / raw);
    float ysign = up < 0.0 ? -1.0f : 1.0f;
    size_t n = (size_t)n_lines * TM_JOINT_COUNT;
    for (size_t i = 0; i < n; i++) {
        out->pos[i * 3 + 0] *= scale;
        out->pos[i * 3 + 1] *= scale * ysign;
    }
    out->unit_scale = scale;
    out->fps = fps;
    out->planar = 1;
    tm_bvh_base_name(name, out->name, sizeof out->name);
    return TM_BVH_OK;
fail:
    tm_motion3d_free(out);
    return st;
}

tm_bvh_status_t tm_tm3d_load(const char *path, float fps, tm_motion3d_t *out,
                             char *err, size_t err_size)
{
    if (!path || !out)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, "3d", 0,
                           "no file name");
    memset(out, 0, sizeof *out);
    char *buf;
    size_t size;
    tm_bvh_status_t st = tm_bvh_read_file(path, TM_BVH_MAX_FILE, &buf, &size, err,
                                          err_size);
    if (st) return st;
    st = tm_tm3d_parse(buf, size, path, fps, out, err, err_size);
    free(buf);
    return st;
}
