/* hint_blend.c — the static hint's alignment and blending (design §4.1).
 * The sketch at half resolution gives the alignment points; each top image
 * is decoded from the database's edge images, its oriented planes built,
 * its shift searched (±15 px in x, then in y), and it is weighted locally
 * (agreement map) and globally (votes × alignment) into a sum.  The
 * global weight is the votes relative to the best match, so the lines
 * several good matches share are dark and a weak match's own lines fade;
 * the sum, its contrast normalised (the strongest lines reach the
 * shadow strength, traces below a floor dropped, a square-root curve
 * between), upsampled to 300×300, is the shadow.  The paper's variant (and
 * TM_STATIC_HINT_FLAG_PRODUCT_BLEND) weighs linearly and multiplies the sum by
 * its own strongly blurred copy instead.  The blended pose of the top
 * images is returned with the shadow.
 *
 * Depends on hintdb (edge images, poses). */
#include "hint_internal.h"

#include <math.h>
#include <string.h>

/* The old blend (the paper's): linear weights, the sum times its blur. */
static inline int product_blend(const tm_static_hint_t *h)
{
    return (h->params.flags & (TM_STATIC_HINT_FLAG_PAPER | TM_STATIC_HINT_FLAG_PRODUCT_BLEND)) != 0;
}

/* ---- phase: alignment -------------------------------------------------------- */

/* The sketch at half resolution: per 2×2 block the strongest edge pixel,
 * with its orientation in the 4 coarse bins (0 vertical edge, 2 horizontal,
 * the BICE convention); the alignment points are a uniform subset. */
void hint_align_prep_run(tm_static_hint_t *h)
{
    uint32_t count = 0;
    for (int y = 0; y < AS; y++) {
        const uint8_t *m0 = h->edge_map.mag + 2 * y * W, *m1 = m0 + W;
        uint8_t *out = h->sketch_half + y * AS;
        for (int x = 0; x < AS; x++) {
            uint8_t a = m0[2 * x] > m0[2 * x + 1] ? m0[2 * x] : m0[2 * x + 1];
            uint8_t b = m1[2 * x] > m1[2 * x + 1] ? m1[2 * x] : m1[2 * x + 1];
            out[x] = a > b ? a : b;
            count += out[x] != 0;
        }
    }
    uint32_t step = (count + TM_STATIC_HINT_ALIGN_POINTS - 1) / TM_STATIC_HINT_ALIGN_POINTS;
    if (step == 0) step = 1;
    int n = 0;
    uint32_t k = 0, wsum = 0;
    for (int y = 0; y < AS && n < TM_STATIC_HINT_ALIGN_POINTS; y++)
        for (int x = 0; x < AS && n < TM_STATIC_HINT_ALIGN_POINTS; x++) {
            if (!h->sketch_half[y * AS + x]) continue;
            if (k++ % step) continue;
            /* orientation of the strongest of the four pixels */
            int best = -1, bm = -1;
            for (int j = 0; j < 4; j++) {
                int i = (2 * y + (j >> 1)) * W + 2 * x + (j & 1);
                if (h->edge_map.mag[i] > bm) { bm = h->edge_map.mag[i]; best = i; }
            }
            h->point_x[n] = (uint8_t)x;
            h->point_y[n] = (uint8_t)y;
            h->point_ori[n] = (uint8_t)(((h->edge_map.ori[best] + TM_EDGE_ORI_LEVELS / 8) /
                                   (TM_EDGE_ORI_LEVELS / 4)) & 3);
            h->point_weight[n] = h->sketch_half[y * AS + x];
            wsum += h->point_weight[n];
            n++;
        }
    h->n_points = n;
    h->points_weight = wsum;
    /* the agreement map's denominator (sketch pixels near p) depends on the
     * sketch only: its integral image and the list of sketch pixels are
     * made once here, not once per image */
    const int S = AS + 1;
    int32_t *den = h->integral[1];
    memset(den, 0, S * sizeof *den);
    int ns = 0;
    for (int y = 0; y < AS; y++) {
        int32_t rd = 0;
        const uint8_t *sk = h->sketch_half + y * AS;
        int32_t *row = den + (y + 1) * S, *up = den + y * S;
        row[0] = 0;
        for (int x = 0; x < AS; x++) {
            if (sk[x]) { rd++; h->sketch_pixels[ns++] = (uint16_t)(y * AS + x); }
            row[x + 1] = up[x + 1] + rd;
        }
    }
    h->n_sketch_pixels = ns;
    memset(h->blend_sum, 0, sizeof h->blend_sum);
    h->phase = h->n_top > 0 ? TM_STATIC_HINT_PH_ALIGN : TM_STATIC_HINT_PH_BLEND;
    h->cursor = 0;
    h->sub = 0;
}

/* The stored edge image of a database figure (FORMAT.md §6) decoded
 * straight to half resolution by 2×2 maximum (thin lines survive); only
 * its ink runs are visited (tm_db_edge_reader_next).  The stream was
 * validated at open: every run ends inside the image. */
static void edges_decode_half(const tm_db_t *db, uint32_t image, uint8_t *out)
{
    memset(out, 0, TM_STATIC_HINT_APIX);
    tm_db_edge_reader_t rd;
    if (tm_db_edge_reader_begin(db, image, &rd) != 0) return;
    uint8_t lv[TM_DB_EDGE_RUN_MAX];
    uint32_t start, n;
    while ((n = tm_db_edge_reader_next(&rd, &start, lv)) != 0) {
        uint32_t y = start / W, x = start - y * W;
        uint8_t *row = out + (y >> 1) * AS;
        for (uint32_t k = 0; k < n; k++) {
            uint8_t v = (uint8_t)(17 * lv[k]), *d = row + (x >> 1);
            if (v > *d) *d = v;
            if (++x == W) {
                x = 0;
                y++;
                row = out + (y >> 1) * AS;
            }
        }
    }
}

/* Oriented edge planes of the database image at half resolution: gradient
 * magnitude of its darkness in the plane of its coarse orientation, then
 * each plane combined with half of its two neighbours (orientation-weighted
 * correlation, as the authors do). */
static void align_planes(tm_static_hint_t *h, const uint8_t *d)
{
    memset(h->planes, 0, sizeof h->planes);
    for (int y = 1; y < AS - 1; y++) {
        const uint8_t *r0 = d + (y - 1) * AS, *r1 = d + y * AS, *r2 = d + (y + 1) * AS;
        for (int x = 1; x < AS - 1; x++) {
            /* paper: pixels x .. x+5 read only bytes x−1 .. x+6 of the three
             * rows; when all are zero their gradient is, so skip them
             * (database edge images are mostly paper) */
            if (x + 7 <= AS) {
                uint64_t a, b, c;
                memcpy(&a, r0 + x - 1, 8);
                memcpy(&b, r1 + x - 1, 8);
                memcpy(&c, r2 + x - 1, 8);
                if (!(a | b | c)) { x += 5; continue; }
            }
            int gx = (int)r1[x + 1] - (int)r1[x - 1];
            int gy = (int)r2[x] - (int)r0[x];
            if (!(gx | gy)) continue;
            int ax = gx < 0 ? -gx : gx, ay = gy < 0 ? -gy : gy;
            int o;
            /* tan 22.5° ≈ 0.414 ≈ 53/128 */
            if (ay * 128 < ax * 53) o = 0;
            else if (ax * 128 < ay * 53) o = 2;
            else o = (gx > 0) == (gy > 0) ? 1 : 3;
            /* each plane is combined with half of its two neighbours
             * (orientation-weighted correlation, as the authors do); a
             * pixel has one orientation, so its three planes are set here */
            uint16_t m = (uint16_t)(ax + ay);
            int i = y * AS + x;
            h->planes[o][i] = (uint16_t)(2 * m);
            h->planes[(o + 1) & 3][i] = m;
            h->planes[(o + 3) & 3][i] = m;
        }
    }
}

/* Correlation of the sketch points with the planes shifted by (dx, dy)
 * (half-resolution pixels: point p reads the image at p + (dx, dy)). */
static uint32_t align_score(const tm_static_hint_t *h, int dx, int dy)
{
    uint32_t s = 0;
    const uint8_t *px = h->point_x, *py = h->point_y, *po = h->point_ori;
    const uint16_t *pw = h->point_weight;
    const uint16_t *pl = &h->planes[0][0];
    for (int k = 0; k < h->n_points; k++) {
        unsigned x = (unsigned)(px[k] + dx), y = (unsigned)(py[k] + dy);
        if (x >= AS || y >= AS) continue;
        s += (uint32_t)pw[k] * pl[po[k] * TM_STATIC_HINT_APIX + y * AS + x];
    }
    return s;
}

/* Box sums of radius r from an integral image (AS+1)². */
static inline int32_t box_sum(const int32_t *ii, int x, int y, int r)
{
    int x0 = x - r < 0 ? 0 : x - r, y0 = y - r < 0 ? 0 : y - r;
    int x1 = x + r + 1 > AS ? AS : x + r + 1, y1 = y + r + 1 > AS ? AS : y + r + 1;
    const int S = AS + 1;
    return ii[y1 * S + x1] - ii[y0 * S + x1] - ii[y1 * S + x0] + ii[y0 * S + x0];
}

#define AGREE_RADIUS 10          /* ≈ 20 query px: "blurred" agreement      */
#define AGREE_INK    34          /* darkness levels below this are texture  */

/* The image of top slot i in query (half-resolution) coordinates: pixel
 * (x, y) of the sketch shows the stored image at (x + ox, y + oy). */
static inline unsigned aligned_at(const uint8_t *img, int x, int y, int ox, int oy)
{
    unsigned xx = (unsigned)(x + ox), yy = (unsigned)(y + oy);
    return xx < AS && yy < AS ? img[yy * AS + xx] : 0;
}

/* Top slot i's image at half resolution.  Decoded images are kept with
 * their id: after a stroke the top 10 are mostly the same figures, so an
 * image decoded in the last update is reused (moved to its new slot)
 * instead of decoded again.  tm_static_hint_reset forgets them. */
static int align_cached(const tm_static_hint_t *h, uint32_t image)
{
    for (int j = 0; j < TM_STATIC_HINT_TOP; j++)
        if (h->decoded_ok[j] && h->decoded_image[j] == image) return j;
    return -1;
}

/* Items of the alignment phase, per top image (h->sub): 0 decodes it to
 * half resolution, 1 builds its oriented planes, 2 searches the shift, 3
 * weights it (agreement map, global weight) into the sum.  Split so that
 * no item is more than a fraction of a slice (design §8). */
uint32_t hint_align_cost(const tm_static_hint_t *h)
{
    const tm_static_hint_match_t *m = &h->top[h->cursor];
    switch (h->sub) {
    case 0: {
        if (align_cached(h, m->image) >= 0) return 30;
        uint32_t bytes = m->image < tm_db_image_count(h->db) ? h->db->images[m->image].edge_size : 0;
        return 20 + bytes * COST_DECODE_PER_KB / 1000;
    }
    case 1: return h->n_points > 0 ? COST_PLANES : 1;
    case 2: return 1 + (uint32_t)h->n_points * COST_SEARCH_PER_PT;
    default: return COST_AGREE;
    }
}

static void align_search(tm_static_hint_t *h, tm_static_hint_match_t *m)
{
    int tx2 = m->tx >> 1, ty2 = m->ty >> 1;   /* floor halves */
    int sx = 0, sy = 0;
    uint32_t best = 0;
    if (h->n_points > 0) {
        best = align_score(h, tx2, ty2);
        if (!(h->params.flags & TM_STATIC_HINT_FLAG_NO_ALIGN)) {
            /* ±15 in x, then ±15 in y (the authors' search); ties keep the
             * smaller shift */
            for (int s = 1; s <= TM_STATIC_HINT_ALIGN_RANGE; s++)
                for (int sg = -1; sg <= 1; sg += 2) {
                    uint32_t v = align_score(h, tx2 + sg * s, ty2);
                    if (v > best) { best = v; sx = sg * s; }
                }
            for (int s = 1; s <= TM_STATIC_HINT_ALIGN_RANGE; s++)
                for (int sg = -1; sg <= 1; sg += 2) {
                    uint32_t v = align_score(h, tx2 + sx, ty2 + sg * s);
                    if (v > best) { best = v; sy = sg * s; }
                }
        }
    }
    m->ax = 2 * (tx2 + sx);
    m->ay = 2 * (ty2 + sy);
    m->align_score = h->points_weight ? (float)best / ((float)h->points_weight * 4.0f * 255.0f) : 0.0f;
}

static void align_agree(tm_static_hint_t *h, int i)
{
    tm_static_hint_match_t *m = &h->top[i];
    const uint8_t *img = h->aligned[i];
    const int ox = m->ax / 2, oy = m->ay / 2;
    /* local weight: the share of nearby sketch edges that this image
     * supports (within 1 px), with a prior of 1/agree_prior where there
     * is no sketch, so unsketched parts of a well-matching figure still
     * show, fainter than what agrees with the strokes (design §4.1: "a
     * blurred per-pixel agreement map").  Only sketch pixels can
     * count, so the numerator map is set from the sketch pixel list. */
    const int S = AS + 1;
    uint8_t *hit = h->half_scratch;                     /* scratch: supported pixels */
    memset(hit, 0, TM_STATIC_HINT_APIX);
    for (int k = 0; k < h->n_sketch_pixels; k++) {
        int p = h->sketch_pixels[k], x = p % AS, y = p / AS;
        hit[p] = aligned_at(img, x, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x - 1, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x + 1, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x, y - 1, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x, y + 1, ox, oy) >= AGREE_INK;
    }
    int32_t *num = h->integral[0];
    const int32_t *den = h->integral[1];
    memset(num, 0, S * sizeof *num);
    for (int y = 0; y < AS; y++) {
        int32_t rn = 0;
        const uint8_t *hr = hit + y * AS;
        int32_t *row = num + (y + 1) * S, *up = num + y * S;
        row[0] = 0;
        for (int x = 0; x < AS; x++) {
            rn += hr[x];
            row[x + 1] = up[x + 1] + rn;
        }
    }
    /* global weight: the vote score relative to the best match, times the
     * alignment correlation.  Linear: with a database of distinct poses
     * the ten matches are ten different figures, and where several of them
     * agree the shadow is darkest; a steeper weight (the cube was tried)
     * shows the best match alone, which for a pose the database lacks is
     * one wrong figure (drawings' chamfer 7.5 against 5.7 px) */
    float g = (float)m->score / (float)(h->top[0].score > 0 ? h->top[0].score : 1);
    g *= 0.5f + m->align_score;
    m->weight = g;
    const float prior = (h->params.flags & TM_STATIC_HINT_FLAG_PAPER) ? 1.0f : (float)h->params.agree_prior;
    /* the image's own pixels, in query coordinates (paper skipped 8 at a
     * time) */
    int y0 = oy > 0 ? 0 : -oy, y1 = AS - (oy > 0 ? oy : 0);
    int x0 = ox > 0 ? 0 : -ox, x1 = AS - (ox > 0 ? ox : 0);
    for (int y = y0; y < y1; y++) {
        const uint8_t *src = img + (y + oy) * AS + ox;
        float *acc = h->blend_sum + y * AS;
        for (int x = x0; x < x1; x++) {
            if (x + 8 <= x1) {
                uint64_t w8;
                memcpy(&w8, src + x, 8);
                if (!w8) { x += 7; continue; }
            }
            unsigned a = src[x];
            if (!a) continue;
            float nn = (float)box_sum(num, x, y, AGREE_RADIUS);
            float dd = (float)box_sum(den, x, y, AGREE_RADIUS);
            acc[x] += g * ((nn + 1.0f) / (dd + prior)) * (float)a;
        }
    }
}

static void align_decode(tm_static_hint_t *h, int i)
{
    uint32_t image = h->top[i].image;
    int j = align_cached(h, image);
    if (j == i) return;
    if (j >= 0) {
        /* swap slots i and j (half_scratch is free here) */
        memcpy(h->half_scratch, h->aligned[i], TM_STATIC_HINT_APIX);
        memcpy(h->aligned[i], h->aligned[j], TM_STATIC_HINT_APIX);
        memcpy(h->aligned[j], h->half_scratch, TM_STATIC_HINT_APIX);
        uint32_t ti = h->decoded_image[i];
        uint8_t oi = h->decoded_ok[i];
        h->decoded_image[j] = ti;
        h->decoded_ok[j] = oi;
    } else {
        edges_decode_half(h->db, image, h->aligned[i]);
    }
    h->decoded_image[i] = image;
    h->decoded_ok[i] = 1;
}

void hint_align_run(tm_static_hint_t *h)
{
    int i = h->cursor;
    tm_static_hint_match_t *m = &h->top[i];
    switch (h->sub) {
    case 0: align_decode(h, i); break;
    case 1: if (h->n_points > 0) align_planes(h, h->aligned[i]); break;
    case 2: align_search(h, m); break;
    default: align_agree(h, i); break;
    }
    if (++h->sub < 4) return;
    h->sub = 0;
    if (++h->cursor >= h->n_top) {
        h->phase = TM_STATIC_HINT_PH_BLEND;
        h->cursor = 0;
    }
}

/* ---- phase: blend ------------------------------------------------------------ */

#define BLEND_RADIUS 8           /* box radius, applied twice (≈ σ 6.5 at
                                    half resolution: "strongly blurred")     */

static void box_blur_rows(const float *in, float *out, int r)
{
    for (int y = 0; y < AS; y++) {
        const float *s = in + y * AS;
        float *d = out + y * AS;
        float acc = 0.0f;
        for (int x = 0; x <= r && x < AS; x++) acc += s[x];
        for (int x = 0; x < AS; x++) {
            d[x] = acc;
            if (x + r + 1 < AS) acc += s[x + r + 1];
            if (x - r >= 0) acc -= s[x - r];
        }
    }
}

static void box_blur_cols(const float *in, float *out, int r)
{
    for (int x = 0; x < AS; x++) {
        float acc = 0.0f;
        for (int y = 0; y <= r && y < AS; y++) acc += in[y * AS + x];
        for (int y = 0; y < AS; y++) {
            out[y * AS + x] = acc;
            if (y + r + 1 < AS) acc += in[(y + r + 1) * AS + x];
            if (y - r >= 0) acc -= in[(y - r) * AS + x];
        }
    }
}

/* The paper's blend: the sum times its own strongly blurred version keeps
 * edges where the matches agree in position and fades the rest (design
 * §4.1), linear in the product up to its maximum.  0 when empty. */
static int blend_product(tm_static_hint_t *h, uint8_t *q)
{
    box_blur_rows(h->blend_sum, h->blend_tmp, BLEND_RADIUS);
    box_blur_cols(h->blend_tmp, h->blend_blur, BLEND_RADIUS);
    box_blur_rows(h->blend_blur, h->blend_tmp, BLEND_RADIUS);
    box_blur_cols(h->blend_tmp, h->blend_blur, BLEND_RADIUS);
    float mx = 0.0f;
    for (int i = 0; i < TM_STATIC_HINT_APIX; i++) {
        float v = h->blend_sum[i] * h->blend_blur[i];
        h->blend_tmp[i] = v;
        if (v > mx) mx = v;
    }
    if (!(mx > 0.0f)) return 0;
    float k = (float)h->params.shadow_strength / mx;
    for (int i = 0; i < TM_STATIC_HINT_APIX; i++) {
        float v = h->blend_tmp[i];
        q[i] = v > 0.0f ? (uint8_t)(v * k + 0.5f) : 0;
    }
    return 1;
}

#define BLEND_REF_SHARE  0.004f  /* the reference level: the strongest 0.4 %
                                    of the shadow's non-zero pixels reach
                                    the full strength (enough of them that
                                    the upsampled shadow still does: the
                                    linear weights spread the top levels
                                    over more lines)                         */
#define BLEND_FLOOR      0.18f   /* traces below this share of it are
                                    dropped (one outlier's stray lines; with
                                    the linear weights more outliers show,
                                    0.15 left the photos' clutter at 0.111) */
#define BLEND_LEVELS     1024    /* histogram levels of the reference       */

/* The default blend: the weighted sum, its contrast normalised.  The
 * reference is a high quantile of the non-zero sum, not its maximum, so
 * one spot where every match has a line does not make the rest faint;
 * above the floor the level follows a square root, so the lines one good
 * match alone draws are still visible beside the consensus, which is
 * darkest.  0 when empty. */
static int blend_normalised(tm_static_hint_t *h, uint8_t *q)
{
    float mx = 0.0f;
    for (int i = 0; i < TM_STATIC_HINT_APIX; i++)
        if (h->blend_sum[i] > mx) mx = h->blend_sum[i];
    if (!(mx > 0.0f)) return 0;
    /* the quantile, from a histogram of the sum */
    uint32_t hist[BLEND_LEVELS];
    memset(hist, 0, sizeof hist);
    uint32_t nz = 0;
    const float toh = (float)(BLEND_LEVELS - 1) / mx;
    for (int i = 0; i < TM_STATIC_HINT_APIX; i++) {
        float v = h->blend_sum[i];
        if (v <= 0.0f) continue;
        hist[(int)(v * toh)]++;
        nz++;
    }
    uint32_t above = (uint32_t)((float)nz * BLEND_REF_SHARE), c = 0;
    int lv = BLEND_LEVELS - 1;
    while (lv > 0 && c + hist[lv] <= above) c += hist[lv--];
    float ref = ((float)lv + 1.0f) / toh;
    const float strength = (float)h->params.shadow_strength;
    for (int i = 0; i < TM_STATIC_HINT_APIX; i++) {
        float u = h->blend_sum[i] / ref;
        if (u > 1.0f) u = 1.0f;
        u = (u - BLEND_FLOOR) / (1.0f - BLEND_FLOOR);
        q[i] = u > 0.0f ? (uint8_t)(strength * sqrtf(u) + 0.5f) : 0;
    }
    return 1;
}

void hint_blend_run(tm_static_hint_t *h)
{
    /* the matches as shown: by their final weight (votes × alignment), the
     * paper's variant by votes alone; stable, so equal weights keep the
     * vote order */
    for (int i = 0; i < h->n_top; i++) {
        tm_static_hint_match_t m = h->top[i];
        int j = i;
        if (!(h->params.flags & TM_STATIC_HINT_FLAG_PAPER))
            while (j > 0 && h->shown[j - 1].weight < m.weight) { h->shown[j] = h->shown[j - 1]; j--; }
        h->shown[j] = m;
    }
    uint8_t *q = h->half_scratch;                      /* reuse: 8-bit half-res hint */
    h->has_hint = product_blend(h) ? blend_product(h, q) : blend_normalised(h, q);
    if (h->has_hint) {
        /* up to 300×300, bilinear (weights ¾ ¼), separable: the horizontal
         * pass h = 3·q[x0] + q[x1] once per half-resolution row, then each
         * output row is (3·h[y0] + h[y1] + 8) / 16 — the same integers as
         * 9a + 3b + 3c + d, in a third of the operations */
        uint16_t *hh = h->upsample;
        for (int y = 0; y < AS; y++) {
            const uint8_t *r = q + y * AS;
            uint16_t *o = hh + y * W;
            o[0] = (uint16_t)(4 * r[0]);
            for (int x = 1; x < AS; x++) o[2 * x] = (uint16_t)(3 * r[x] + r[x - 1]);
            for (int x = 0; x < AS - 1; x++) o[2 * x + 1] = (uint16_t)(3 * r[x] + r[x + 1]);
            o[W - 1] = (uint16_t)(4 * r[AS - 1]);
        }
        for (int y = 0; y < W; y++) {
            int y0 = y >> 1, y1 = (y & 1) ? (y0 + 1 < AS ? y0 + 1 : y0) : (y0 > 0 ? y0 - 1 : 0);
            const uint16_t *ra = hh + y0 * W, *rb = hh + y1 * W;
            uint8_t *out = h->hint + y * W;
            for (int x = 0; x < W; x++) out[x] = (uint8_t)((3 * ra[x] + rb[x] + 8) >> 4);
        }
    } else {
        memset(h->hint, 0, sizeof h->hint);
    }
    /* the poses behind the hint: blended over the matches with a known pose,
     * each moved by its alignment, in document units (design §4.2 uses it) */
    float wsum = 0.0f, pose[TM_DB_POSE_JOINTS][2];
    memset(pose, 0, sizeof pose);
    for (int i = 0; i < h->n_top; i++) {
        tm_db_image_t info;
        if (tm_db_image_get(h->db, h->top[i].image, &info) != 0 || !info.pose_known) continue;
        float w = h->top[i].weight;
        if (w <= 0.0f) continue;
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
            pose[j][0] += w * (info.pose[j][0] - (float)h->top[i].ax);
            pose[j][1] += w * (info.pose[j][1] - (float)h->top[i].ay);
        }
        wsum += w;
    }
    h->has_pose = wsum > 0.0f;
    if (h->has_pose)
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
            h->pose[j][0] = pose[j][0] / wsum / TM_STATIC_HINT_DOC_SCALE;
            h->pose[j][1] = pose[j][1] / wsum / TM_STATIC_HINT_DOC_SCALE;
        }
    h->phase = TM_STATIC_HINT_PH_DONE;
}
