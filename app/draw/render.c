/* render.c — see render.h. */
#include "render.h"

#include <math.h>
#include <string.h>

/* n pixels of colour c from p, two at a time. */
static inline void span_fill(uint32_t *p, int n, uint32_t c)
{
    uint64_t cc = (uint64_t)c << 32 | c;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        memcpy(p + i, &cc, 8);
        memcpy(p + i + 2, &cc, 8);
    }
    for (; i < n; i++) p[i] = c;
}

void tm_render_fill(tm_image_t *img, tm_rect_t r, uint32_t color)
{
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, img->w, img->h });
    if (tm_rect_empty(r)) return;
    /* the first row pixel by pixel, the others copied from it */
    uint32_t *first = img->px + (size_t)r.y * img->stride + r.x;
    span_fill(first, r.w, color);
    for (int y = r.y + 1; y < r.y + r.h; y++)
        memcpy(img->px + (size_t)y * img->stride + r.x, first, (size_t)r.w * sizeof *first);
}

/* One pixel of a rounded rectangle: coverage from the distance into the
 * corner circle (0 outside the corner squares). */
static inline void round_px(uint32_t *px, float cov, uint32_t color)
{
    if (cov >= 1.0f) *px = color;
    else if (cov > 0.0f) *px = tm_render_blend(*px, color, (unsigned)(cov * 255.0f));
}

void tm_render_round_rect(tm_image_t *img, tm_rect_t r, int radius, uint32_t color,
                          tm_rect_t clip)
{
    tm_rect_t c = tm_rect_intersect(tm_rect_intersect(r, clip), (tm_rect_t){ 0, 0, img->w, img->h });
    if (tm_rect_empty(c)) return;
    float rad = (float)radius;
    float lx = (float)r.x + rad, hx = (float)(r.x + r.w) - rad;
    float ly = (float)r.y + rad, hy = (float)(r.y + r.h) - rad;
    /* columns whose centre lies between the corner circles' centres: there
     * the distance is |dy| alone (hypotf(0, dy) is |dy| exactly), the same
     * along the row */
    int xi0 = (int)ceilf(lx - 0.5f), xi1 = (int)floorf(hx - 0.5f) + 1;
    xi0 = xi0 < c.x ? c.x : xi0 > c.x + c.w ? c.x + c.w : xi0;
    xi1 = xi1 < xi0 ? xi0 : xi1 > c.x + c.w ? c.x + c.w : xi1;
    for (int y = c.y; y < c.y + c.h; y++) {
        uint32_t *row = img->px + (size_t)y * img->stride;
        float py = (float)y + 0.5f;
        float cy = py < ly ? ly : py > hy ? hy : py;
        float dy = py - cy;
        for (int x = c.x; x < xi0; x++) {
            float px = (float)x + 0.5f;
            float cx = px < lx ? lx : px > hx ? hx : px;
            float dx = px - cx;
            round_px(&row[x], rad + 0.5f - (dy == 0.0f ? fabsf(dx) : hypotf(dx, dy)), color);
        }
        float cov = rad + 0.5f - fabsf(dy);
        if (cov >= 1.0f) span_fill(row + xi0, xi1 - xi0, color);
        else if (cov > 0.0f) for (int x = xi0; x < xi1; x++) round_px(&row[x], cov, color);
        for (int x = xi1; x < c.x + c.w; x++) {
            float px = (float)x + 0.5f;
            float cx = px < lx ? lx : px > hx ? hx : px;
            float dx = px - cx;
            round_px(&row[x], rad + 0.5f - (dy == 0.0f ? fabsf(dx) : hypotf(dx, dy)), color);
        }
    }
}

void tm_render_frame_rect(tm_image_t *img, tm_rect_t r, int t, uint32_t color, tm_rect_t clip)
{
    tm_rect_t sides[4] = { { r.x, r.y, r.w, t }, { r.x, r.y + r.h - t, r.w, t },
                           { r.x, r.y, t, r.h }, { r.x + r.w - t, r.y, t, r.h } };
    for (int i = 0; i < 4; i++) tm_render_fill(img, tm_rect_intersect(sides[i], clip), color);
}

tm_rect_t tm_render_doc_rect(const float *bb, tm_xform_t xf, int pad)
{
    int x0 = (int)floorf(xf.ox + bb[0] * xf.scale) - pad;
    int y0 = (int)floorf(xf.oy + bb[1] * xf.scale) - pad;
    int x1 = (int)ceilf(xf.ox + bb[2] * xf.scale) + pad;
    int y1 = (int)ceilf(xf.oy + bb[3] * xf.scale) + pad;
    return (tm_rect_t){ x0, y0, x1 - x0, y1 - y0 };
}

/* The columns of row py (relative to the capsule's start) whose pixel
 * centres may lie within distance R of the segment (0,0)–(dx,dy): the
 * row's cut through the stadium, widened by a pixel against rounding.
 * Pixels outside it get no coverage from the capsule. */
static int stadium_span(float py, float dx, float dy, float len2, float R, float *xl, float *xr)
{
    float lo = 1e30f, hi = -1e30f;
    if (fabsf(py) < R) {
        float w = sqrtf(R * R - py * py);
        lo = -w; hi = w;
    }
    float qy = py - dy;
    if (fabsf(qy) < R) {
        float w = sqrtf(R * R - qy * qy);
        if (dx - w < lo) lo = dx - w;
        if (dx + w > hi) hi = dx + w;
    }
    if (len2 > 1e-12f) {
        /* the band: 0 ≤ t ≤ 1 and distance to the line below R */
        float len = sqrtf(len2), a = -1e30f, b = 1e30f;
        if (fabsf(dx) > 1e-6f) {
            float t0 = -py * dy / dx, t1 = (len2 - py * dy) / dx;
            a = t0 < t1 ? t0 : t1;
            b = t0 < t1 ? t1 : t0;
        } else if (py * dy < 0 || py * dy > len2) {
            a = 1; b = 0;
        }
        if (fabsf(dy) > 1e-6f) {
            float p0 = (py * dx - R * len) / dy, p1 = (py * dx + R * len) / dy;
            float q0 = p0 < p1 ? p0 : p1, q1 = p0 < p1 ? p1 : p0;
            if (q0 > a) a = q0;
            if (q1 < b) b = q1;
        } else if (fabsf(py) >= R) {
            a = 1; b = 0;
        }
        if (a <= b) {
            if (a < lo) lo = a;
            if (b > hi) hi = b;
        }
    }
    if (lo > hi) return 0;
    *xl = lo - 0.0625f;
    *xr = hi + 0.0625f;
    return 1;
}

/* The coverage of pixels [x, x + 4) of one capsule row, with
 * Advanced SIMD on aarch64: the same IEEE operations in the same order as
 * the scalar loop in capsule() (no fused multiply-add), so the same bytes. */
#if defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define CAPSULE_SIMD 1
/* The capsule's constants as vectors, made once a capsule. */
/* thin: a radius along it may be below half a pixel (a hairline's
 * coverage is capped at twice its radius); else the cap is 1 throughout. */
typedef struct { float32x4_t ax, dx, dy, inv, ra, rbra, half, one, two, k255; int32x4_t lane; int thin; } capsule_v;

static inline capsule_v capsule_vectors(float ax, float dx, float dy, float inv, float ra, float rbra)
{
    static const int32_t lane[4] = { 0, 1, 2, 3 };
    float rmin = rbra < 0 ? ra + rbra : ra;
    return (capsule_v){ vdupq_n_f32(ax), vdupq_n_f32(dx), vdupq_n_f32(dy), vdupq_n_f32(inv), vdupq_n_f32(ra),
                        vdupq_n_f32(rbra), vdupq_n_f32(0.5f), vdupq_n_f32(1.0f), vdupq_n_f32(2.0f),
                        vdupq_n_f32(255.0f), vld1q_s32(lane), rmin < 0.5f + 1.0f / 64 };
}

/* Pixel centres x + lane + 0.5 of four pixels from x (exact in float). */
static inline float32x4_t capsule_centres(const capsule_v *v, int x)
{
    return vaddq_f32(vcvtq_f32_s32(vaddq_s32(vdupq_n_s32(x), v->lane)), v->half);
}

/* cx: the four pixel centres (capsule_centres); min and max give what the
 * scalar comparisons give (t is never NaN, and a signed zero t changes no
 * product it enters).  A pixel the scalar test d2 < lim² leaves out gets
 * 0 without it: there sqrt(d2) is lim within a few units in the last
 * place, so cov · 255 + 0.5 is below 1, and a negative cov converts to 0
 * (the conversion saturates). */
static inline uint32x4_t capsule4(const capsule_v *v, float32x4_t cx, float32x4_t py, float32x4_t pdy)
{
    float32x4_t px = vsubq_f32(cx, v->ax);
    float32x4_t t = vmulq_f32(vaddq_f32(vmulq_f32(px, v->dx), pdy), v->inv);
    t = vminq_f32(vmaxq_f32(t, vdupq_n_f32(0.0f)), v->one);
    float32x4_t ex = vsubq_f32(px, vmulq_f32(t, v->dx));
    float32x4_t ey = vsubq_f32(py, vmulq_f32(t, v->dy));
    float32x4_t r = vaddq_f32(v->ra, vmulq_f32(v->rbra, t));
    float32x4_t d2 = vaddq_f32(vmulq_f32(ex, ex), vmulq_f32(ey, ey));
    float32x4_t lim = vaddq_f32(r, v->half);
    float32x4_t cov = vsubq_f32(lim, vsqrtq_f32(d2));
    if (v->thin) cov = vminq_f32(cov, vbslq_f32(vcltq_f32(r, v->half), vmulq_f32(v->two, r), v->one));
    else cov = vminq_f32(cov, v->one);
    return vcvtq_u32_f32(vaddq_f32(vmulq_f32(cov, v->k255), v->half));
}

/* max() of four pixels' coverage into row[x .. x + 3]. */
static inline void capsule_store4(uint8_t *row, int x, uint32x4_t a)
{
    uint32_t w;
    memcpy(&w, row + x, 4);
    uint16x4_t n = vmovn_u32(a);
    uint8x8_t a8 = vmovn_u16(vcombine_u16(n, n));
    w = vget_lane_u32(vreinterpret_u32_u8(vmax_u8(vreinterpret_u8_u32(vdup_n_u32(w)), a8)), 0);
    memcpy(row + x, &w, 4);
}
#else
#define CAPSULE_SIMD 0
#endif

/* Coverage of one tapered capsule from (ax, ay, ra) to (bx, by, rb). */
static int tiles_meet(const tm_tiles_t *t, tm_rect_t box)
{
    int tx0 = box.x >> t->shift, tx1 = (box.x + box.w - 1) >> t->shift;
    int ty0 = box.y >> t->shift, ty1 = (box.y + box.h - 1) >> t->shift;
    if (tx1 >= t->w) tx1 = t->w - 1;
    if (ty1 >= t->h) ty1 = t->h - 1;
    for (int ty = ty0 < 0 ? 0 : ty0; ty <= ty1; ty++)
        for (int tx = tx0 < 0 ? 0 : tx0; tx <= tx1; tx++)
            if (t->on[ty * t->w + tx]) return 1;
    return 0;
}

static tm_rect_t capsule(uint8_t *mask, int stride, float ax, float ay, float ra,
                         float bx, float by, float rb, tm_rect_t clip, const tm_tiles_t *tiles)
{
    float rmax = ra > rb ? ra : rb;
    /* the pixels whose centre lies within rmax + 0.5 of the segment's box
     * (a 1/64 pixel more against rounding): no other can get coverage */
    float m = rmax + 0.5f + 0.015625f;
    int x0 = (int)ceilf(fminf(ax, bx) - m - 0.5f), x1 = (int)floorf(fmaxf(ax, bx) + m - 0.5f) + 1;
    int y0 = (int)ceilf(fminf(ay, by) - m - 0.5f), y1 = (int)floorf(fmaxf(ay, by) + m - 0.5f) + 1;
    tm_rect_t box = tm_rect_intersect((tm_rect_t){ x0, y0, x1 - x0, y1 - y0 }, clip);
    if (tm_rect_empty(box)) return box;
    if (tiles && !tiles_meet(tiles, box)) return (tm_rect_t){ 0, 0, 0, 0 };
    float dx = bx - ax, dy = by - ay;
    float len2 = dx * dx + dy * dy;
    float inv = len2 > 1e-12f ? 1.0f / len2 : 0.0f;
    float R = rmax + 0.5f;
#if CAPSULE_SIMD
    capsule_v cv = capsule_vectors(ax, dx, dy, inv, ra, rb - ra);
#endif
    for (int y = box.y; y < box.y + box.h; y++) {
        uint8_t *row = mask + (size_t)y * stride;
        float py = (float)y + 0.5f - ay;
        int xa = box.x, xb = box.x + box.w - 1;
        /* a narrow box is quicker evaluated whole, four pixels at a time,
         * than cut to the stadium first */
        if (!CAPSULE_SIMD || box.w > 16) {
            float sl, sr;
            if (!stadium_span(py, dx, dy, len2, R, &sl, &sr)) continue;
            /* pixel x has px = x + 0.5 − ax */
            float fl = ceilf(sl + ax - 0.5f), fr = floorf(sr + ax - 0.5f);
            if (fl > (float)xa) xa = (int)fl;
            if (fr < (float)xb) xb = (int)fr;
        }
        int x = xa;
#if CAPSULE_SIMD
        /* four at a time; the last four end at xb, over pixels already
         * done if need be (max() of the same value changes nothing) */
        float32x4_t vpy = vdupq_n_f32(py), vpdy = vdupq_n_f32(py * dy);
        if (xb - xa < 3) {
            /* fewer than four: one four moved inside the clip (pixels
             * outside the capsule's box get no coverage) */
            int x4 = xa + 3 < clip.x + clip.w ? xa : clip.x + clip.w - 4;
            if (x4 >= clip.x && x4 <= xa) {
                capsule_store4(row, x4, capsule4(&cv, capsule_centres(&cv, x4), vpy, vpdy));
                x = xb + 1;
            }
        } else {
            /* the centres step by four, exactly */
            float32x4_t cx = capsule_centres(&cv, x), four = vdupq_n_f32(4.0f);
            for (; x + 3 <= xb; x += 4, cx = vaddq_f32(cx, four)) {
                uint32_t w;
                memcpy(&w, row + x, 4);
                if (w == 0xffffffffu) continue;   /* full already: max() cannot raise them */
                capsule_store4(row, x, capsule4(&cv, cx, vpy, vpdy));
            }
            if (x <= xb) {
                capsule_store4(row, xb - 3, capsule4(&cv, capsule_centres(&cv, xb - 3), vpy, vpdy));
                x = xb + 1;
            }
        }
#endif
        for (; x <= xb; x++) {
            if (row[x] == 255) continue;   /* full already: max() cannot raise it */
            float px = (float)x + 0.5f - ax;
            float t = (px * dx + py * dy) * inv;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            float ex = px - t * dx, ey = py - t * dy;
            float r = ra + (rb - ra) * t;
            float d2 = ex * ex + ey * ey;
            float lim = r + 0.5f;
            if (d2 >= lim * lim) continue;
            float cov = lim - sqrtf(d2);
            /* a hairline never covers a pixel fully */
            float full = r < 0.5f ? 2.0f * r : 1.0f;
            if (cov > full) cov = full;
            unsigned a = (unsigned)(cov * 255.0f + 0.5f);
            if (a > row[x]) row[x] = (uint8_t)a;
        }
    }
    return box;
}

tm_rect_t tm_render_stroke_mask(uint8_t *mask, int stride, const tm_sample_t *s, uint32_t n,
                                float width, tm_xform_t xf, tm_rect_t clip)
{
    return tm_render_stroke_mask_tiles(mask, stride, s, n, width, xf, clip, NULL);
}

tm_rect_t tm_render_stroke_mask_tiles(uint8_t *mask, int stride, const tm_sample_t *s, uint32_t n,
                                      float width, tm_xform_t xf, tm_rect_t clip, const tm_tiles_t *tiles)
{
    tm_rect_t touched = { 0, 0, 0, 0 };
    if (n == 0) return touched;
    float half = 0.5f * xf.scale;
    float ax = xf.ox + s[0].x * xf.scale, ay = xf.oy + s[0].y * xf.scale;
    float ra = tm_doc_ink_width(width, s[0].p) * half;
    if (n == 1) return capsule(mask, stride, ax, ay, ra, ax, ay, ra, clip, tiles);
    for (uint32_t i = 1; i < n; i++) {
        float bx = xf.ox + s[i].x * xf.scale, by = xf.oy + s[i].y * xf.scale;
        float rb = tm_doc_ink_width(width, s[i].p) * half;
        /* cheap reject before the per-pixel loop */
        float rm = (ra > rb ? ra : rb) + 1.0f;
        if (fmaxf(ax, bx) + rm >= clip.x && fminf(ax, bx) - rm <= clip.x + clip.w &&
            fmaxf(ay, by) + rm >= clip.y && fminf(ay, by) - rm <= clip.y + clip.h)
            touched = tm_rect_union(touched, capsule(mask, stride, ax, ay, ra, bx, by, rb, clip, tiles));
        ax = bx; ay = by; ra = rb;
    }
    return touched;
}

void tm_render_mask_blend(tm_image_t *img, uint8_t *mask, tm_rect_t r, uint32_t color,
                          unsigned alpha)
{
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, img->w, img->h });
    for (int y = r.y; y < r.y + r.h; y++) {
        uint32_t *row = img->px + (size_t)y * img->stride;
        uint8_t *m = mask + (size_t)y * img->stride;
        for (int x = r.x; x < r.x + r.w; x++) {
            unsigned a = m[x];
            if (!a) continue;
            m[x] = 0;
            a = alpha == 255 ? a : (a * alpha + 127) / 255;
            row[x] = a == 255 ? color : tm_render_blend(row[x], color, a);
        }
    }
}

void tm_render_stroke(tm_image_t *img, uint8_t *mask, const tm_sample_t *s, uint32_t n,
                      float width, tm_xform_t xf, tm_rect_t clip, uint32_t color,
                      unsigned alpha)
{
    clip = tm_rect_intersect(clip, (tm_rect_t){ 0, 0, img->w, img->h });
    tm_rect_t r = tm_render_stroke_mask(mask, img->stride, s, n, width, xf, clip);
    tm_render_mask_blend(img, mask, r, color, alpha);
}

void tm_render_frame_strokes(tm_image_t *img, uint8_t *mask, const tm_doc_t *doc,
                             const tm_frame_t *f, tm_xform_t xf, tm_rect_t clip,
                             uint32_t color, unsigned alpha)
{
    if (!f) return;
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, f->strokes[i]);
        if (!s) continue;
        tm_rect_t sr = tm_render_doc_rect(s->bbox, xf, 2);
        if (tm_rect_empty(tm_rect_intersect(sr, clip))) continue;
        tm_render_stroke(img, mask, tm_doc_stroke_samples(doc, s), s->n_samples, s->width,
                         xf, clip, color, alpha);
    }
}
