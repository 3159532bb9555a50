/* hint_support.h — helpers shared by the static-hint test, benchmark and
 * evaluation (header-only, static functions): synthetic stick figures with
 * known poses, line drawing into 300×300 grey images, a synthetic hint
 * database built through the real writer, a PNG reader for the shared
 * edge images and a parser for Quick, Draw! drawings (ndjson lines).
 *
 * Synthetic figures stand in for db-builder's mannequin renders: a head
 * ring, a trunk and four two-bone limbs at random joint angles, each with
 * its exact 16-joint pose (skeleton.h order), so the engine's pose output
 * and retrieval can be checked without shared data.
 * Depends on hintdb.h, io/hintdb_writer.h, edgemap.h, bice.h, minhash.h,
 * libpng. */
#ifndef TM_STATIC_HINT_SUPPORT_H
#define TM_STATIC_HINT_SUPPORT_H

#include <math.h>
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shadow/bice.h"
#include "shadow/edgemap.h"
#include "shadow/hintdb.h"
#include "io/hintdb_writer.h"
#include "shadow/minhash.h"
#include "motion/skeleton.h"

#define HS_W TM_EDGE_SIZE

static inline uint32_t hs_rand(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}
static inline float hs_randf(uint32_t *s) { return (float)hs_rand(s) / (float)(1u << 24); }

/* Draws a line of width w (pixels) as ink (value 0) into grey. */
static inline void hs_line(uint8_t *grey, float x0, float y0, float x1, float y1, float w)
{
    float r = 0.5f * w;
    int bx0 = (int)floorf(fminf(x0, x1) - r - 1), bx1 = (int)ceilf(fmaxf(x0, x1) + r + 1);
    int by0 = (int)floorf(fminf(y0, y1) - r - 1), by1 = (int)ceilf(fmaxf(y0, y1) + r + 1);
    if (bx0 < 0) bx0 = 0;
    if (by0 < 0) by0 = 0;
    if (bx1 > HS_W) bx1 = HS_W;
    if (by1 > HS_W) by1 = HS_W;
    float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = by0; y < by1; y++)
        for (int x = bx0; x < bx1; x++) {
            float px = (float)x + 0.5f - x0, py = (float)y + 0.5f - y0;
            float t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0f;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            float ex = px - t * dx, ey = py - t * dy;
            if (ex * ex + ey * ey <= r * r) grey[y * HS_W + x] = 0;
        }
}

static inline void hs_ring(uint8_t *grey, float cx, float cy, float rad, float w)
{
    const int n = 16;
    for (int i = 0; i < n; i++) {
        float a0 = 6.2831853f * (float)i / n, a1 = 6.2831853f * (float)(i + 1) / n;
        hs_line(grey, cx + rad * cosf(a0), cy + rad * sinf(a0), cx + rad * cosf(a1),
                cy + rad * sinf(a1), w);
    }
}

/* A random stick-figure pose (image pixels, y down), centred near (150, 150). */
static inline void hs_figure_pose(uint32_t seed, float pose[TM_DB_POSE_JOINTS][2])
{
    uint32_t s = seed * 2654435761u + 17;
    for (int i = 0; i < 3; i++) hs_rand(&s);
    float cx = 150 + 20 * (hs_randf(&s) - 0.5f), cy = 160 + 10 * (hs_randf(&s) - 0.5f);
    float lean = 0.3f * (hs_randf(&s) - 0.5f);
    float P[TM_DB_POSE_JOINTS][2];
    P[TM_JOINT_ROOT][0] = cx; P[TM_JOINT_ROOT][1] = cy;
    P[TM_JOINT_SPINE][0] = cx + 60 * sinf(lean); P[TM_JOINT_SPINE][1] = cy - 60 * cosf(lean);
    P[TM_JOINT_NECK][0] = cx + 75 * sinf(lean); P[TM_JOINT_NECK][1] = cy - 75 * cosf(lean);
    P[TM_JOINT_HEAD][0] = cx + 95 * sinf(lean); P[TM_JOINT_HEAD][1] = cy - 95 * cosf(lean);
    /* limbs: (root joint, first, second) with lengths */
    static const int limb[4][3] = {
        { TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW, TM_JOINT_L_WRIST },
        { TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW, TM_JOINT_R_WRIST },
        { TM_JOINT_L_HIP, TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE },
        { TM_JOINT_R_HIP, TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE },
    };
    for (int l = 0; l < 4; l++) {
        int arm = l < 2;
        float side = (l & 1) ? 1.0f : -1.0f;
        float bx = arm ? P[TM_JOINT_SPINE][0] + side * 14 : cx + side * 10;
        float by = arm ? P[TM_JOINT_SPINE][1] : cy;
        float a1 = arm ? 3.1415926f * (0.5f + side * (0.15f + 0.7f * hs_randf(&s)))
                       : 3.1415926f * (0.5f + side * 0.05f + 0.5f * (hs_randf(&s) - 0.5f));
        float a2 = a1 + (arm ? 1.6f : 1.2f) * (hs_randf(&s) - 0.5f);
        float L1 = arm ? 38.0f : 50.0f, L2 = arm ? 34.0f : 48.0f;
        P[limb[l][0]][0] = bx; P[limb[l][0]][1] = by;
        P[limb[l][1]][0] = bx + L1 * cosf(a1); P[limb[l][1]][1] = by + L1 * sinf(a1);
        P[limb[l][2]][0] = P[limb[l][1]][0] + L2 * cosf(a2);
        P[limb[l][2]][1] = P[limb[l][1]][1] + L2 * sinf(a2);
    }
    memcpy(pose, P, sizeof P);
}

/* Draws a pose as a figure (grey, ink 0 on 255) with an offset; with
 * `part` < 1 only that share of the bones is drawn (a partial sketch). */
static inline void hs_figure_draw(uint8_t *grey, const float pose[TM_DB_POSE_JOINTS][2],
                                  float ox, float oy, float width, float part)
{
    int nb = 0, keep = (int)(part * (TM_BONE_COUNT + 1) + 0.5f);
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int c = tm_skeleton_bones[b].child, p = tm_skeleton_bones[b].parent;
        if (c == TM_JOINT_HEAD) continue;            /* the head is a ring */
        if (nb++ >= keep) continue;
        hs_line(grey, pose[p][0] + ox, pose[p][1] + oy, pose[c][0] + ox, pose[c][1] + oy, width);
    }
    if (nb < keep || part >= 1.0f)
        hs_ring(grey, pose[TM_JOINT_HEAD][0] + ox, pose[TM_JOINT_HEAD][1] + oy, 14, width);
}

/* Adds one grey figure to a writer (the db-builder path: edge map, 30 px
 * grid of descriptors, sketches). */
static inline tm_db_status_t hs_db_add(tm_db_writer_t *w, const uint8_t *grey, const char *source,
                                    uint32_t frame, const float (*pose)[2], tm_edgemap_t *em,
                                    tm_edgemap_work_t *ew, tm_bice_work_t *bw,
                                    const tm_minhash_t *mh)
{
    static tm_db_patch_t patches[TM_BICE_DB_GRID * TM_BICE_DB_GRID];
    static uint8_t dark[TM_EDGE_PIXELS];
    tm_edgemap_compute(em, grey, ew);
    uint32_t n = tm_db_describe_image(em, bw, mh, patches);
    for (int i = 0; i < TM_EDGE_PIXELS; i++) dark[i] = (uint8_t)(255 - grey[i]);
    tm_db_image_in_t in;
    memset(&in, 0, sizeof in);
    in.source = source;
    in.clip = TM_DB_NO_CLIP;
    in.frame = frame;
    if (pose) {
        in.pose_known = 1;
        memcpy(in.pose, pose, sizeof in.pose);
    }
    return tm_db_writer_add_image(w, &in, dark, patches, n, NULL);
}

/* Writes a database of n synthetic figures (seeds 0..n−1) to path. */
static inline tm_db_status_t hs_db_synthetic(const char *path, int n)
{
    static tm_edgemap_t em;
    static tm_edgemap_work_t ew;
    static tm_bice_work_t bw;
    static tm_minhash_t mh;
    static uint8_t grey[TM_EDGE_PIXELS];
    tm_edgemap_work_init(&ew);
    tm_bice_work_init(&bw);
    tm_minhash_init(&mh, TM_MINHASH_SEED);
    tm_db_writer_t *w;
    tm_db_writer_params_t prm = { 12 };
    tm_db_status_t e = tm_db_writer_open(&w, path, &prm);
    if (e) return e;
    static const char *names[TM_JOINT_COUNT];
    for (int j = 0; j < TM_JOINT_COUNT; j++) names[j] = tm_skeleton_joint_id((tm_joint_t)j);
    tm_db_writer_set_skeleton(w, names, tm_skeleton_parent, TM_JOINT_COUNT);
    for (int i = 0; i < n; i++) {
        float pose[TM_DB_POSE_JOINTS][2];
        hs_figure_pose((uint32_t)i, pose);
        memset(grey, 255, sizeof grey);
        hs_figure_draw(grey, (const float (*)[2])pose, 0, 0, 2.0f, 1.0f);
        e = hs_db_add(w, grey, "synthetic", (uint32_t)i, (const float (*)[2])pose, &em, &ew, &bw, &mh);
        if (e) { tm_db_writer_abort(w); return e; }
    }
    return tm_db_writer_finish(w, NULL, 0);
}

/* Reads an 8-bit 300×300 grey PNG (other sizes/formats: -1). */
static inline int hs_png_read_grey(const char *path, uint8_t *out)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) return -1;
    if (img.width != HS_W || img.height != HS_W) { png_image_free(&img); return -1; }
    img.format = PNG_FORMAT_GRAY;
    if (!png_image_finish_read(&img, NULL, out, 0, NULL)) return -1;
    return 0;
}

/* Writes an RGB PNG (w × h, 3 bytes per pixel). */
static inline int hs_png_write_rgb(const char *path, const uint8_t *rgb, int w, int h)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)w;
    img.height = (png_uint_32)h;
    img.format = PNG_FORMAT_RGB;
    return png_image_write_to_file(&img, path, 0, rgb, 0, NULL) ? 0 : -1;
}

/* One line of Quick, Draw! ndjson, "drawing":[[[x...],[y...]],...]: its
 * points into pts (at most max_pts), stroke s from starts[s] to
 * starts[s + 1] (at most max_strokes; starts holds max_strokes + 1); the
 * number of strokes, 0 when the line has no drawing. */
static inline int hs_qd_parse(const char *line, float (*pts)[2], int *starts, int max_pts, int max_strokes)
{
    const char *p = strstr(line, "\"drawing\":");
    if (!p) return 0;
    p += 10;
    int ns = 0, np = 0;
    /* each stroke: [[xs],[ys]] */
    while ((p = strstr(p, "[[")) && ns < max_strokes) {
        p += 2;
        while (*p == '[') p++;          /* the first stroke opens with "[[[" */
        float xs[1024], ys[1024];
        int nx = 0, ny = 0;
        char *e;
        while (*p && *p != ']' && nx < 1024) { xs[nx++] = strtof(p, &e); p = e; if (*p == ',') p++; }
        p = strchr(p, '[');
        if (!p) break;
        p++;
        while (*p && *p != ']' && ny < 1024) { ys[ny++] = strtof(p, &e); p = e; if (*p == ',') p++; }
        int k = nx < ny ? nx : ny;
        starts[ns++] = np;
        for (int i = 0; i < k && np < max_pts; i++) { pts[np][0] = xs[i]; pts[np][1] = ys[i]; np++; }
        p = strchr(p, ']');
        if (!p) break;
    }
    starts[ns] = np;
    return ns;
}

#endif
