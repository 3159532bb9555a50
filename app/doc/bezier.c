/* bezier.c — see bezier.h.  Schneider's algorithm, written for fixed memory. */
#include "bezier.h"

#include <math.h>

#define FIT_NEWTON_ITERS 4

static tm_vec2_t v2(float x, float y) { return (tm_vec2_t){ x, y }; }
static tm_vec2_t v_sub(tm_vec2_t a, tm_vec2_t b) { return v2(a.x - b.x, a.y - b.y); }
static tm_vec2_t v_add(tm_vec2_t a, tm_vec2_t b) { return v2(a.x + b.x, a.y + b.y); }
static tm_vec2_t v_scale(tm_vec2_t a, float s) { return v2(a.x * s, a.y * s); }
static float v_dot(tm_vec2_t a, tm_vec2_t b) { return a.x * b.x + a.y * b.y; }
static float v_len(tm_vec2_t a) { return sqrtf(v_dot(a, a)); }
static tm_vec2_t v_norm(tm_vec2_t a)
{
    float l = v_len(a);
    return l > 1e-12f ? v_scale(a, 1.0f / l) : v2(1.0f, 0.0f);
}
static tm_vec2_t pt(const tm_sample_t *s) { return v2(s->x, s->y); }

tm_vec2_t tm_bezier_eval(const tm_vec2_t *c, float t)
{
    float u = 1.0f - t;
    float b0 = u * u * u, b1 = 3 * u * u * t, b2 = 3 * u * t * t, b3 = t * t * t;
    return v2(b0 * c[0].x + b1 * c[1].x + b2 * c[2].x + b3 * c[3].x,
              b0 * c[0].y + b1 * c[1].y + b2 * c[2].y + b3 * c[3].y);
}

static tm_vec2_t eval_d1(const tm_vec2_t *c, float t)
{
    float u = 1.0f - t;
    tm_vec2_t a = v_scale(v_sub(c[1], c[0]), 3 * u * u);
    tm_vec2_t b = v_scale(v_sub(c[2], c[1]), 6 * u * t);
    tm_vec2_t d = v_scale(v_sub(c[3], c[2]), 3 * t * t);
    return v_add(v_add(a, b), d);
}

static tm_vec2_t eval_d2(const tm_vec2_t *c, float t)
{
    tm_vec2_t a = v_add(v_sub(c[2], v_scale(c[1], 2)), c[0]);
    tm_vec2_t b = v_add(v_sub(c[3], v_scale(c[2], 2)), c[1]);
    return v_add(v_scale(a, 6 * (1 - t)), v_scale(b, 6 * t));
}

static void chord_params(const tm_sample_t *d, int first, int last, float *u)
{
    u[first] = 0.0f;
    for (int i = first + 1; i <= last; i++)
        u[i] = u[i - 1] + v_len(v_sub(pt(&d[i]), pt(&d[i - 1])));
    float total = u[last];
    for (int i = first + 1; i <= last; i++)
        u[i] = total > 0 ? u[i] / total : (float)(i - first) / (float)(last - first);
}

/* Least-squares cubic with end tangents t1 (at the start, pointing in) and
 * t2 (at the end, pointing back). */
static void fit_segment(const tm_sample_t *d, int first, int last, const float *u,
                        tm_vec2_t t1, tm_vec2_t t2, tm_vec2_t *c)
{
    tm_vec2_t p0 = pt(&d[first]), p3 = pt(&d[last]);
    float c00 = 0, c01 = 0, c11 = 0, x0 = 0, x1 = 0;
    for (int i = first; i <= last; i++) {
        float t = u[i], s = 1 - t;
        float b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
        tm_vec2_t a1 = v_scale(t1, b1), a2 = v_scale(t2, b2);
        c00 += v_dot(a1, a1); c01 += v_dot(a1, a2); c11 += v_dot(a2, a2);
        tm_vec2_t tmp = v_sub(pt(&d[i]), v_add(v_scale(p0, b0 + b1), v_scale(p3, b2 + b3)));
        x0 += v_dot(a1, tmp); x1 += v_dot(a2, tmp);
    }
    float det = c00 * c11 - c01 * c01;
    float seg = v_len(v_sub(p3, p0));
    float alpha1 = 0, alpha2 = 0;
    if (fabsf(det) > 1e-12f) {
        alpha1 = (x0 * c11 - x1 * c01) / det;
        alpha2 = (c00 * x1 - c01 * x0) / det;
    }
    float eps = 1e-6f * seg;
    /* Degenerate or wild arms (far longer than the chord) make control
     * polygons that deform badly when rigged: fall back to the chord
     * heuristic and let the error split the piece instead. */
    if (!(alpha1 > eps) || !(alpha2 > eps) || alpha1 > 2 * seg || alpha2 > 2 * seg)
        alpha1 = alpha2 = seg / 3.0f;
    c[0] = p0;
    c[1] = v_add(p0, v_scale(t1, alpha1));
    c[2] = v_add(p3, v_scale(t2, alpha2));
    c[3] = p3;
}

static float max_error(const tm_sample_t *d, int first, int last, const float *u,
                       const tm_vec2_t *c, int *split)
{
    float worst = 0;
    *split = (first + last) / 2;
    for (int i = first + 1; i < last; i++) {
        tm_vec2_t e = v_sub(tm_bezier_eval(c, u[i]), pt(&d[i]));
        float d2 = v_dot(e, e);
        if (d2 >= worst) { worst = d2; *split = i; }
    }
    return worst;
}

static void reparameterise(const tm_sample_t *d, int first, int last, float *u,
                           const tm_vec2_t *c)
{
    for (int i = first; i <= last; i++) {
        tm_vec2_t q = v_sub(tm_bezier_eval(c, u[i]), pt(&d[i]));
        tm_vec2_t q1 = eval_d1(c, u[i]), q2 = eval_d2(c, u[i]);
        float num = v_dot(q, q1);
        float den = v_dot(q1, q1) + v_dot(q, q2);
        if (fabsf(den) > 1e-12f) {
            float t = u[i] - num / den;
            u[i] = t < 0 ? 0 : t > 1 ? 1 : t;
        }
    }
}

typedef struct {
    tm_vec2_t *out;
    uint32_t n_out, max_out;
    int overflow;
} fit_out_t;

static void emit(fit_out_t *o, const tm_vec2_t *c)
{
    if (o->n_out == 0) {
        if (o->max_out < 4) { o->overflow = 1; return; }
        o->out[o->n_out++] = c[0];
    } else if (o->n_out + 3 > o->max_out) {
        o->overflow = 1; return;
    }
    o->out[o->n_out++] = c[1];
    o->out[o->n_out++] = c[2];
    o->out[o->n_out++] = c[3];
}

static void fit_range(const tm_sample_t *d, int first, int last, tm_vec2_t t1,
                      tm_vec2_t t2, float tol2, float *u, fit_out_t *o)
{
    tm_vec2_t c[4];
    if (o->overflow) return;
    if (last - first == 1) {
        tm_vec2_t p0 = pt(&d[first]), p3 = pt(&d[last]);
        float dist = v_len(v_sub(p3, p0)) / 3.0f;
        c[0] = p0; c[1] = v_add(p0, v_scale(t1, dist));
        c[2] = v_add(p3, v_scale(t2, dist)); c[3] = p3;
        /* A straight piece: the tangents may disagree with the chord, and
         * then the "line" bulges; use the chord itself so the bound holds. */
        tm_vec2_t chord = v_norm(v_sub(p3, p0));
        c[1] = v_add(p0, v_scale(chord, dist));
        c[2] = v_sub(p3, v_scale(chord, dist));
        emit(o, c);
        return;
    }
    chord_params(d, first, last, u);
    fit_segment(d, first, last, u, t1, t2, c);
    int split;
    float err = max_error(d, first, last, u, c, &split);
    if (err <= tol2) { emit(o, c); return; }
    if (err <= tol2 * 16.0f) {
        for (int it = 0; it < FIT_NEWTON_ITERS; it++) {
            reparameterise(d, first, last, u, c);
            fit_segment(d, first, last, u, t1, t2, c);
            err = max_error(d, first, last, u, c, &split);
            if (err <= tol2) { emit(o, c); return; }
        }
    }
    if (split <= first) split = first + 1;
    if (split >= last) split = last - 1;
    tm_vec2_t tc = v_norm(v_sub(pt(&d[split - 1]), pt(&d[split + 1])));
    fit_range(d, first, split, t1, tc, tol2, u, o);
    fit_range(d, split, last, v_scale(tc, -1.0f), t2, tol2, u, o);
}

int tm_bezier_fit(const tm_sample_t *pts, uint32_t n, float tol,
                  tm_vec2_t *out, uint32_t max_out, float *scratch_u)
{
    fit_out_t o = { out, 0, max_out, 0 };
    if (n == 0) return 0;
    if (n == 1) {
        /* A dot: a degenerate segment keeps the chain well formed. */
        if (max_out < 4) return -1;
        for (int i = 0; i < 4; i++) out[i] = pt(&pts[0]);
        return 4;
    }
    tm_vec2_t t1 = v_norm(v_sub(pt(&pts[1]), pt(&pts[0])));
    tm_vec2_t t2 = v_norm(v_sub(pt(&pts[n - 2]), pt(&pts[n - 1])));
    fit_range(pts, 0, (int)n - 1, t1, t2, tol * tol, scratch_u, &o);
    return o.overflow ? -1 : (int)o.n_out;
}

float tm_bezier_max_distance(const tm_sample_t *pts, uint32_t n,
                             const tm_vec2_t *chain, uint32_t n_chain)
{
    float worst = 0;
    if (n_chain < 4) return INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        float best = INFINITY;
        for (uint32_t s = 0; s + 3 < n_chain; s += 3)
            for (int k = 0; k <= 512; k++) {
                tm_vec2_t e = v_sub(tm_bezier_eval(chain + s, (float)k / 512.0f), pt(&pts[i]));
                float d = v_len(e);
                if (d < best) best = d;
            }
        if (best > worst) worst = best;
    }
    return worst;
}
