/* test_render.c — the renderer's fast paths against the plain per-pixel
 * code they replace (kept here as the reference): a stroke's mask (each
 * capsule visited only along the rows' cuts through it) and a rounded
 * rectangle (straight parts filled without hypotf) give the same bytes,
 * over random strokes, hairlines, dots, axis-aligned segments, thumbnail
 * scale and clips (on aarch64, the Advanced SIMD path too). */
#include "tm_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "draw/render.h"

#define W 160
#define H 120

/* Coverage of one tapered capsule from (ax, ay, ra) to (bx, by, rb). */
static tm_rect_t ref_capsule(uint8_t *mask, int stride, float ax, float ay, float ra,
                         float bx, float by, float rb, tm_rect_t clip)
{
    float rmax = ra > rb ? ra : rb;
    int x0 = (int)floorf(fminf(ax, bx) - rmax - 1), x1 = (int)ceilf(fmaxf(ax, bx) + rmax + 1);
    int y0 = (int)floorf(fminf(ay, by) - rmax - 1), y1 = (int)ceilf(fmaxf(ay, by) + rmax + 1);
    tm_rect_t box = tm_rect_intersect((tm_rect_t){ x0, y0, x1 - x0, y1 - y0 }, clip);
    if (tm_rect_empty(box)) return box;
    float dx = bx - ax, dy = by - ay;
    float len2 = dx * dx + dy * dy;
    float inv = len2 > 1e-12f ? 1.0f / len2 : 0.0f;
    for (int y = box.y; y < box.y + box.h; y++) {
        uint8_t *row = mask + (size_t)y * stride;
        float py = (float)y + 0.5f - ay;
        for (int x = box.x; x < box.x + box.w; x++) {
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

static tm_rect_t ref_stroke_mask(uint8_t *mask, int stride, const tm_sample_t *s, uint32_t n,
                                float width, tm_xform_t xf, tm_rect_t clip)
{
    tm_rect_t touched = { 0, 0, 0, 0 };
    if (n == 0) return touched;
    float half = 0.5f * xf.scale;
    float ax = xf.ox + s[0].x * xf.scale, ay = xf.oy + s[0].y * xf.scale;
    float ra = tm_doc_ink_width(width, s[0].p) * half;
    if (n == 1) return ref_capsule(mask, stride, ax, ay, ra, ax, ay, ra, clip);
    for (uint32_t i = 1; i < n; i++) {
        float bx = xf.ox + s[i].x * xf.scale, by = xf.oy + s[i].y * xf.scale;
        float rb = tm_doc_ink_width(width, s[i].p) * half;
        /* cheap reject before the per-pixel loop */
        float rm = (ra > rb ? ra : rb) + 1.0f;
        if (fmaxf(ax, bx) + rm >= clip.x && fminf(ax, bx) - rm <= clip.x + clip.w &&
            fmaxf(ay, by) + rm >= clip.y && fminf(ay, by) - rm <= clip.y + clip.h)
            touched = tm_rect_union(touched, ref_capsule(mask, stride, ax, ay, ra, bx, by, rb, clip));
        ax = bx; ay = by; ra = rb;
    }
    return touched;
}

static void ref_round_rect(tm_image_t *img, tm_rect_t r, int radius, uint32_t color,
                          tm_rect_t clip)
{
    tm_rect_t c = tm_rect_intersect(tm_rect_intersect(r, clip), (tm_rect_t){ 0, 0, img->w, img->h });
    float rad = (float)radius;
    for (int y = c.y; y < c.y + c.h; y++) {
        uint32_t *row = img->px + (size_t)y * img->stride;
        float py = (float)y + 0.5f;
        for (int x = c.x; x < c.x + c.w; x++) {
            float px = (float)x + 0.5f;
            /* distance into the corner circle, when in a corner square */
            float cx = px < r.x + rad ? r.x + rad : px > r.x + r.w - rad ? r.x + r.w - rad : px;
            float cy = py < r.y + rad ? r.y + rad : py > r.y + r.h - rad ? r.y + r.h - rad : py;
            float d = hypotf(px - cx, py - cy);
            float cov = rad + 0.5f - d;
            if (cov >= 1.0f) row[x] = color;
            else if (cov > 0.0f) row[x] = tm_render_blend(row[x], color, (unsigned)(cov * 255.0f));
        }
    }
}


static float frand(float a, float b) { return a + (b - a) * (float)rand() / (float)RAND_MAX; }

static void test_stroke_mask_matches_reference(void **st)
{
    (void)st;
    static uint8_t got[W * H], want[W * H];
    static tm_sample_t s[64];
    srand(11);
    for (int rep = 0; rep < 400; rep++) {
        uint32_t n = 1 + (uint32_t)(rand() % 40);
        float x = frand(-20, W + 20), y = frand(-20, H + 20), step = rep % 4 == 0 ? 0.01f : frand(0.2f, 9.0f);
        int axis = rep % 7;   /* 1: horizontal, 2: vertical runs */
        for (uint32_t i = 0; i < n; i++) {
            s[i] = (tm_sample_t){ x, y, frand(0, 1), i };
            float a = frand(0, 6.2831853f);
            x += axis == 1 ? step : axis == 2 ? 0 : step * cosf(a);
            y += axis == 2 ? step : axis == 1 ? 0 : step * sinf(a);
        }
        float width = rep % 5 == 0 ? 0.3f : frand(0.5f, 30.0f);
        tm_xform_t xf = { rep % 6 == 1 ? 0.12f : frand(0.3f, 2.0f), frand(-10, 10), frand(-10, 10) };
        tm_rect_t clip = rep % 3 ? (tm_rect_t){ 0, 0, W, H }
                                 : (tm_rect_t){ rand() % 60, rand() % 40, 20 + rand() % 100, 20 + rand() % 80 };
        clip = tm_rect_intersect(clip, (tm_rect_t){ 0, 0, W, H });
        memset(got, 0, sizeof got);
        memset(want, 0, sizeof want);
        tm_rect_t a = tm_render_stroke_mask(got, W, s, n, width, xf, clip);
        tm_rect_t b = ref_stroke_mask(want, W, s, n, width, xf, clip);
        if (memcmp(got, want, sizeof got) != 0) fail_msg("stroke %d: the mask differs from the reference", rep);
        /* the rectangle returned holds every pixel the stroke covers (it
         * may be tighter than the reference's boxes) */
        (void)b;
        for (int py = 0; py < H; py++)
            for (int px = 0; px < W; px++)
                if (want[py * W + px] && !tm_rect_contains(a, px, py))
                    fail_msg("stroke %d: pixel %d,%d is covered outside the rectangle returned", rep, px, py);
    }
}

static void test_round_rect_matches_reference(void **st)
{
    (void)st;
    static uint32_t got[W * H], want[W * H];
    srand(5);
    for (int rep = 0; rep < 300; rep++) {
        for (int i = 0; i < W * H; i++) got[i] = want[i] = 0x102030u + (uint32_t)i * 77u;
        tm_image_t gi = { got, W, H, W }, wi = { want, W, H, W };
        tm_rect_t r = { rand() % 140 - 20, rand() % 100 - 20, rand() % 120, rand() % 90 };
        int rad = rep % 9 == 0 ? 0 : rand() % 40;
        tm_rect_t clip = rep % 2 ? (tm_rect_t){ 0, 0, W, H } : (tm_rect_t){ rand() % 80, rand() % 60, rand() % 100, rand() % 80 };
        tm_render_round_rect(&gi, r, rad, 0xfbfaf7u, clip);
        ref_round_rect(&wi, r, rad, 0xfbfaf7u, clip);
        if (memcmp(got, want, sizeof got) != 0) fail_msg("rectangle %d: differs from the reference", rep);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stroke_mask_matches_reference),
        cmocka_unit_test(test_round_rect_matches_reference),
    };
    return cmocka_run_group_tests_name("render", tests, NULL, NULL);
}
