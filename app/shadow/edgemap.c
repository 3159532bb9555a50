/* edgemap.c — see edgemap.h.  Edge strength and orientation (design §4.1).
 *
 * Every stage is computed only over the pixels the requested output
 * rectangle depends on (the σ 3 average reaches 9 px, the gradient 1 px, the
 * σ 0.5 blur 1 px), with clamp-to-edge borders, so a rectangle update equals
 * the same pixels of a full computation bit for bit. */
#include "edgemap.h"

#include <math.h>
#include <string.h>

#include "tm_math.h"

#define W TM_EDGE_SIZE

#if defined(__GNUC__)
typedef float tm_f32x4_t __attribute__((vector_size(16)));
#endif


static tm_box_t rect_grow(tm_box_t r, int d)
{
    tm_box_t g = { r.x0 - d, r.y0 - d, r.x1 + d, r.y1 + d };
    g.x0 = tm_clampi(g.x0, 0, W); g.y0 = tm_clampi(g.y0, 0, W);
    g.x1 = tm_clampi(g.x1, 0, W); g.y1 = tm_clampi(g.y1, 0, W);
    return g;
}

void tm_edgemap_work_init(tm_edgemap_work_t *work)
{
    float sum = 0.0f;
    for (int i = -TM_EDGE_AVG_RADIUS; i <= TM_EDGE_AVG_RADIUS; i++) {
        float k = expf(-(float)(i * i) / (2.0f * TM_EDGE_AVG_SIGMA * TM_EDGE_AVG_SIGMA));
        work->kernel[i + TM_EDGE_AVG_RADIUS] = k;
        sum += k;
    }
    for (int i = 0; i < 2 * TM_EDGE_AVG_RADIUS + 1; i++) work->kernel[i] /= sum;
    /* σ 0.5: taps beyond ±1 weigh e^-8 ≈ 3e-4 and are dropped. */
    float e = expf(-1.0f / (2.0f * TM_EDGE_BLUR_SIGMA * TM_EDGE_BLUR_SIGMA));
    work->blur_k0 = 1.0f / (1.0f + 2.0f * e);
    work->blur_k1 = e / (1.0f + 2.0f * e);
    work->ready = 1;
}

/* Orientation of the gradient (gx, gy) modulo π, quantised to
 * TM_EDGE_ORI_LEVELS.  A polynomial atan (max error ≈ 0.004 rad, well under
 * the 0.049 rad level width) replaces atan2f, which is ~10× dearer on the
 * board and is called for every edge pixel of every query. */
static uint8_t orientation_quantise(float gx, float gy)
{
    /* fold into gy >= 0: θ and θ+π are the same orientation */
    if (gy < 0.0f || (gy == 0.0f && gx < 0.0f)) { gx = -gx; gy = -gy; }
    float ax = fabsf(gx), ay = gy;
    float t;                                   /* angle in [0, π/2] from +x */
    if (ax >= ay) {
        float z = ay / (ax > 0.0f ? ax : 1.0f);
        t = z * (0.7853982f + 0.273f * (1.0f - z));
    } else {
        float z = ax / ay;
        t = 1.5707963f - z * (0.7853982f + 0.273f * (1.0f - z));
    }
    float theta = gx >= 0.0f ? t : 3.1415927f - t;          /* [0, π] */
    /* level q is centred on q·π/64, so axis-aligned edges are exact levels */
    int q = (int)(theta * ((float)TM_EDGE_ORI_LEVELS / 3.1415927f) + 0.5f);
    if (q >= TM_EDGE_ORI_LEVELS) q -= TM_EDGE_ORI_LEVELS;   /* θ ≈ π is 0 */
    return (uint8_t)q;
}

/* The rectangles of one computation: r the output, ra the gradient it
 * reads (grown by the average's radius), rb the blur (grown by 1), rh the
 * horizontal blur pass and flat-row test (grown by 1 again). */
typedef struct {
    tm_box_t r, ra, rb, rh;
} edge_rects_t;

/* Row y of out, over the columns of r, set to "no edge". */
static void rows_clear(tm_edgemap_t *out, tm_box_t r, int y)
{
    memset(out->mag + y * W + r.x0, 0, (size_t)(r.x1 - r.x0));
    memset(out->ori + y * W + r.x0, 0, (size_t)(r.x1 - r.x0));
}

/* Flat paper: a grey row whose pixels (over the columns the blur reads)
 * all hold one value.  Where grey rows y−2 … y+2 are flat with the same
 * value, the blur is the same number at every pixel of rows y−1 … y+1, so
 * the gradient of row y is exactly +0 and its output is "no edge"; those
 * rows skip the blur, the gradient and the average.  Everything that is
 * computed is computed as without skipping, so the map is bit for bit the
 * same.  Sets work->gnz (1: gradient row y may be non-zero) over ra and
 * returns whether any row may be. */
static int flat_rows(const uint8_t *grey, tm_edgemap_work_t *work, const edge_rects_t *e)
{
    const tm_box_t ra = e->ra, rb = e->rb, rh = e->rh;
    int cx0 = rb.x0 > 0 ? rb.x0 - 1 : 0, cx1 = rb.x1 < W ? rb.x1 + 1 : W;
    int16_t *flatv = work->flatv;       /* value of a flat grey row, or −1 */
    uint8_t *gnz = work->gnz;
    for (int y = rh.y0; y < rh.y1; y++) {
        const uint8_t *g = grey + y * W;
        uint8_t v = g[cx0];
        int x = cx0 + 1;
        while (x < cx1 && g[x] == v) x++;
        flatv[y] = x >= cx1 ? (int16_t)v : (int16_t)-1;
    }
    int any_row = 0;
    for (int y = ra.y0; y < ra.y1; y++) {
        int lo = y - 2 < rh.y0 ? rh.y0 : y - 2, hi = y + 2 >= rh.y1 ? rh.y1 - 1 : y + 2;
        int nz = flatv[lo] < 0;
        for (int j = lo + 1; j <= hi && !nz; j++) nz = flatv[j] != flatv[lo];
        gnz[y] = (uint8_t)nz;
        any_row |= nz;
    }
    return any_row;
}

/* σ 0.5 blur over rb, the rows a non-flat gradient row reads: horizontal
 * into tmp (rows rb grown by 1), then vertical into blur. */
static void blur_rows(const uint8_t *grey, tm_edgemap_work_t *work, const edge_rects_t *e)
{
    const tm_box_t ra = e->ra, rb = e->rb, rh = e->rh;
    float *blur = work->blur, *tmp = work->tmp;
    const float k0 = work->blur_k0, k1 = work->blur_k1;
    const uint8_t *gnz = work->gnz;
    /* blur row y is needed when a non-flat gradient row reads it */
    uint8_t *bneed = work->bneed;
    for (int y = rb.y0; y < rb.y1; y++) {
        int need = 0;
        for (int j = y - 1; j <= y + 1 && !need; j++)
            if (j >= ra.y0 && j < ra.y1 && gnz[j]) need = 1;
        bneed[y] = (uint8_t)need;
    }
    for (int y = rh.y0; y < rh.y1; y++) {
        int need = (y - 1 >= rb.y0 && y - 1 < rb.y1 && bneed[y - 1]) ||
                   (y >= rb.y0 && y < rb.y1 && bneed[y]) ||
                   (y + 1 >= rb.y0 && y + 1 < rb.y1 && bneed[y + 1]);
        if (!need) continue;
        const uint8_t *g = grey + y * W;
        float *t = tmp + y * W;
        /* clamped ends apart, the interior is branch-free (vectorised) */
        int ix0 = rb.x0 > 1 ? rb.x0 : 1, ix1 = rb.x1 < W - 1 ? rb.x1 : W - 1;
        if (rb.x0 == 0) t[0] = k0 * g[0] + k1 * (float)(g[0] + g[1]);
        for (int x = ix0; x < ix1; x++) t[x] = k0 * g[x] + k1 * (float)(g[x - 1] + g[x + 1]);
        if (rb.x1 == W) t[W - 1] = k0 * g[W - 1] + k1 * (float)(g[W - 2] + g[W - 1]);
    }
    for (int y = rb.y0; y < rb.y1; y++) {
        if (!bneed[y]) continue;
        int yu = y > 0 ? y - 1 : 0, yd = y < W - 1 ? y + 1 : W - 1;
        const float *tc = tmp + y * W, *tu = tmp + yu * W, *td = tmp + yd * W;
        float *b = blur + y * W;
        for (int x = rb.x0; x < rb.x1; x++) b[x] = k0 * tc[x] + k1 * (tu[x] + td[x]);
    }
}

/* Gradient magnitude over ra (central differences, grey levels / px). */
static void gradient_rows(tm_edgemap_work_t *work, const edge_rects_t *e)
{
    const tm_box_t ra = e->ra;
    const float *blur = work->blur;
    float *grad = work->grad;
    for (int y = ra.y0; y < ra.y1; y++) {
        if (!work->gnz[y]) {
            memset(grad + y * W + ra.x0, 0, sizeof(float) * (size_t)(ra.x1 - ra.x0));
            continue;
        }
        int yu = y > 0 ? y - 1 : 0, yd = y < W - 1 ? y + 1 : W - 1;
        const float *bc = blur + y * W, *bu = blur + yu * W, *bd = blur + yd * W;
        float *gr = grad + y * W;
        int ix0 = ra.x0 > 1 ? ra.x0 : 1, ix1 = ra.x1 < W - 1 ? ra.x1 : W - 1;
        for (int x = ra.x0; x < ix0; x++) {          /* clamped left end */
            int xl = x > 0 ? x - 1 : 0;
            float gx = 0.5f * (bc[x + 1] - bc[xl]), gy = 0.5f * (bd[x] - bu[x]);
            gr[x] = sqrtf(gx * gx + gy * gy);
        }
        for (int x = ix0; x < ix1; x++) {
            float gx = 0.5f * (bc[x + 1] - bc[x - 1]), gy = 0.5f * (bd[x] - bu[x]);
            gr[x] = sqrtf(gx * gx + gy * gy);
        }
        for (int x = ix1 > ra.x0 ? ix1 : ra.x0; x < ra.x1; x++) {   /* clamped right end */
            int xr = x < W - 1 ? x + 1 : W - 1, xl = x > 0 ? x - 1 : 0;
            float gx = 0.5f * (bc[xr] - bc[xl]), gy = 0.5f * (bd[x] - bu[x]);
            gr[x] = sqrtf(gx * gx + gy * gy);
        }
    }
}

/* Local average, σ 3: horizontal pass over rows of ra, columns of r, into
 * tmp.  The kernel is symmetric, so each tap pair is added first and then
 * weighted (10 multiplies, not 19).  Interior pixels go four at a time
 * through vector lanes; each lane does exactly the scalar loop's
 * multiplies and adds in the same order (no contraction in ISO C mode), so
 * the result is bit-identical on every target and to the scalar border
 * code. */
static void average_rows(tm_edgemap_work_t *work, const edge_rects_t *e)
{
    const tm_box_t r = e->r, ra = e->ra;
    const float *grad = work->grad;
    float *tmp = work->tmp;
    const float *kern = work->kernel + TM_EDGE_AVG_RADIUS;
    const int R = TM_EDGE_AVG_RADIUS;
    int vx0 = r.x0 > R ? r.x0 : R, vx1 = r.x1 < W - R ? r.x1 : W - R;
    int *pre = work->pre;        /* pre[x + 1]: non-zero gradients in [0, x] of the row */
    for (int y = ra.y0; y < ra.y1; y++) {
        const float *gr = grad + y * W;
        float *out_row = tmp + y * W;
        if (!work->gnz[y]) {       /* a zero gradient row averages to +0 */
            memset(out_row + r.x0, 0, sizeof(float) * (size_t)(r.x1 - r.x0));
            continue;
        }
        pre[ra.x0] = 0;
        for (int i = ra.x0; i < ra.x1; i++) pre[i + 1] = pre[i] + (gr[i] != 0.0f);
        int x = r.x0;
        for (; x < r.x1; x++) {
            if (x >= vx0 && x + 4 <= vx1) {
#if defined(__GNUC__)
                for (; x + 4 <= vx1; x += 4) {
                    if (pre[x + 4 + R] == pre[x - R]) {   /* all 19+3 taps zero */
                        memset(out_row + x, 0, 4 * sizeof(float));
                        continue;
                    }
                    tm_f32x4_t acc, v, w;
                    memcpy(&v, gr + x, sizeof v);
                    acc = kern[0] * v;
                    for (int i = 1; i <= R; i++) {
                        memcpy(&v, gr + x - i, sizeof v);
                        memcpy(&w, gr + x + i, sizeof w);
                        acc += kern[i] * (v + w);
                    }
                    memcpy(out_row + x, &acc, sizeof acc);
                }
                if (x >= r.x1) break;
#endif
            }
            float sum = kern[0] * gr[x];
            if (x - R >= 0 && x + R < W) {
                for (int i = 1; i <= R; i++) sum += kern[i] * (gr[x - i] + gr[x + i]);
            } else {
                for (int i = 1; i <= R; i++)
                    sum += kern[i] * (gr[tm_clampi(x - i, 0, W - 1)] + gr[tm_clampi(x + i, 0, W - 1)]);
            }
            out_row[x] = sum;
        }
    }
}

/* The vertical pass of the average for row y into work->row (vector lanes
 * again for interior rows; pixels of zero gradient are not read). */
static void average_column(tm_edgemap_work_t *work, tm_box_t r, int y)
{
    const float *tmp = work->tmp, *kern = work->kernel + TM_EDGE_AVG_RADIUS;
    const int R = TM_EDGE_AVG_RADIUS;
    float *vrow = work->row;
    const float *grow = work->grad + y * W;
    int x = r.x0;
    if (y - R >= 0 && y + R < W) {
#if defined(__GNUC__)
        for (; x + 4 <= r.x1; x += 4) {
            if (grow[x] == 0.0f && grow[x + 1] == 0.0f &&
                grow[x + 2] == 0.0f && grow[x + 3] == 0.0f)
                continue;   /* zero gradient: the average is not read */
            const float *col = tmp + y * W + x;
            tm_f32x4_t acc, v, w;
            memcpy(&v, col, sizeof v);
            acc = kern[0] * v;
            for (int j = 1; j <= R; j++) {
                memcpy(&v, col - j * W, sizeof v);
                memcpy(&w, col + j * W, sizeof w);
                acc += kern[j] * (v + w);
            }
            memcpy(vrow + x, &acc, sizeof acc);
        }
#endif
        for (; x < r.x1; x++) {
            if (grow[x] == 0.0f) continue;
            const float *col = tmp + y * W + x;
            float sum = kern[0] * col[0];
            for (int j = 1; j <= R; j++) sum += kern[j] * (col[-j * W] + col[j * W]);
            vrow[x] = sum;
        }
    } else {
        for (; x < r.x1; x++) {
            float sum = kern[0] * tmp[y * W + x];
            for (int j = 1; j <= R; j++)
                sum += kern[j] * (tmp[tm_clampi(y - j, 0, W - 1) * W + x] + tmp[tm_clampi(y + j, 0, W - 1) * W + x]);
            vrow[x] = sum;
        }
    }
}

/* Output rows of r: the vertical pass, normalisation by the average,
 * threshold and orientation. */
static void output_rows(tm_edgemap_t *out, tm_edgemap_work_t *work, tm_box_t r)
{
    const float *blur = work->blur, *grad = work->grad, *vrow = work->row;
    for (int y = r.y0; y < r.y1; y++) {
        int yu = y > 0 ? y - 1 : 0, yd = y < W - 1 ? y + 1 : W - 1;
        if (!work->gnz[y]) {       /* zero gradient: no edge, whatever the average */
            rows_clear(out, r, y);
            continue;
        }
        const float *grow = grad + y * W;
        average_column(work, r, y);
        for (int x = r.x0; x < r.x1; x++) {
            if (grow[x] == 0.0f) {
                out->mag[y * W + x] = 0;
                out->ori[y * W + x] = 0;
                continue;
            }
            float s = vrow[x];
            float avg = s > TM_EDGE_AVG_FLOOR ? s : TM_EDGE_AVG_FLOOR;
            float m = grad[y * W + x] / avg;
            int i = y * W + x;
            if (m < TM_EDGE_MIN_STRENGTH) {
                out->mag[i] = 0;
                out->ori[i] = 0;
                continue;
            }
            float q = m * TM_EDGE_MAG_SCALE + 0.5f;
            out->mag[i] = (uint8_t)(q >= 255.0f ? 255 : q < 1.0f ? 1 : (int)q);
            int xl = x > 0 ? x - 1 : 0, xr = x < W - 1 ? x + 1 : W - 1;
            out->ori[i] = orientation_quantise(blur[y * W + xr] - blur[y * W + xl],
                                               blur[yd * W + x] - blur[yu * W + x]);
        }
    }
}

void tm_edgemap_compute_rect(tm_edgemap_t *out, const uint8_t *grey,
                             tm_edgemap_work_t *work, tm_box_t rect)
{
    if (!work->ready) tm_edgemap_work_init(work);
    edge_rects_t e;
    e.r = rect_grow(rect, 0);
    if (e.r.x0 >= e.r.x1 || e.r.y0 >= e.r.y1) return;
    e.ra = rect_grow(e.r, TM_EDGE_AVG_RADIUS);   /* grad needed */
    e.rb = rect_grow(e.ra, 1);                   /* blur needed */
    e.rh = rect_grow(e.rb, 1);
    if (!flat_rows(grey, work, &e)) {
        for (int y = e.r.y0; y < e.r.y1; y++) rows_clear(out, e.r, y);
        return;
    }
    blur_rows(grey, work, &e);
    gradient_rows(work, &e);
    average_rows(work, &e);
    output_rows(out, work, e.r);
}

void tm_edgemap_compute(tm_edgemap_t *out, const uint8_t *grey,
                        tm_edgemap_work_t *work)
{
    tm_box_t all = { 0, 0, W, W };
    tm_edgemap_compute_rect(out, grey, work, all);
}

int tm_edgemap_count_rect(const tm_edgemap_t *em, tm_box_t rect)
{
    tm_box_t r = rect_grow(rect, 0);
    int n = 0;
    for (int y = r.y0; y < r.y1; y++)
        for (int x = r.x0; x < r.x1; x++)
            n += em->mag[y * W + x] != 0;
    return n;
}
