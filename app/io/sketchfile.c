/* sketchfile.c — see sketchfile.h. */
#include "sketchfile.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Polylines gathered before fitting them into the canvas. */
typedef struct {
    float xy[TM_SKETCH_MAX_POINTS][2];
    uint32_t start[TM_MAX_FRAME_STROKES + 1];
    uint32_t n_points, n_lines;
    int overflow;
} lines_t;

static lines_t L;
static tm_sample_t samples[TM_MAX_STROKE_SAMPLES];

static void lines_begin(lines_t *l)
{
    if (l->n_lines < TM_MAX_FRAME_STROKES) l->start[l->n_lines] = l->n_points;
}

static void lines_point(lines_t *l, float x, float y)
{
    if (l->n_points >= TM_SKETCH_MAX_POINTS || l->n_lines >= TM_MAX_FRAME_STROKES) { l->overflow = 1; return; }
    l->xy[l->n_points][0] = x;
    l->xy[l->n_points][1] = y;
    l->n_points++;
}

static void lines_end(lines_t *l)
{
    if (l->n_lines >= TM_MAX_FRAME_STROKES) { l->overflow = 1; return; }
    if (l->n_points > l->start[l->n_lines]) l->start[++l->n_lines] = l->n_points;
}

/* Fits the gathered lines into the canvas and adds them as strokes. */
static int lines_commit(lines_t *l, tm_doc_t *doc, const char *name, char *err, size_t errlen)
{
    if (l->overflow) {
        snprintf(err, errlen, "The drawing %s has more strokes or points than a frame can hold.", name);
        return -1;
    }
    if (l->n_lines == 0) {
        snprintf(err, errlen, "The drawing %s has no strokes.", name);
        return -1;
    }
    float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (uint32_t i = 0; i < l->n_points; i++) {
        x0 = fminf(x0, l->xy[i][0]); x1 = fmaxf(x1, l->xy[i][0]);
        y0 = fminf(y0, l->xy[i][1]); y1 = fmaxf(y1, l->xy[i][1]);
    }
    float w = x1 - x0, h = y1 - y0, side = fmaxf(w, h);
    if (!(side > 0) || !isfinite(side)) {
        snprintf(err, errlen, "The drawing %s has no extent (all its points are the same).", name);
        return -1;
    }
    float s = 0.8f * TM_DOC_SIZE / side;
    float ox = 0.5f * TM_DOC_SIZE - 0.5f * (x0 + x1) * s, oy = 0.5f * TM_DOC_SIZE - 0.5f * (y0 + y1) * s;
    int added = 0;
    for (uint32_t k = 0; k < l->n_lines; k++) {
        uint32_t a = l->start[k], b = l->start[k + 1];
        while (a < b) {
            uint32_t n = b - a > TM_MAX_STROKE_SAMPLES ? TM_MAX_STROKE_SAMPLES : b - a;
            for (uint32_t i = 0; i < n; i++)
                samples[i] = (tm_sample_t){ ox + l->xy[a + i][0] * s, oy + l->xy[a + i][1] * s, 0.6f, i * 8 };
            tm_stroke_id_t id;
            tm_doc_status_t st = tm_doc_stroke_create(doc, samples, n, NULL, 0, TM_INK_WIDTH, &id);
            if (st == TM_DOC_OK) st = tm_doc_frame_append(doc, doc->cur, id);
            if (st != TM_DOC_OK) {
                snprintf(err, errlen, "The drawing %s does not fit: %s", name, tm_doc_status_text(st));
                return -1;
            }
            added++;
            a += n;
            if (a < b) a--;   /* the continuation starts where the piece ended */
        }
    }
    return added;
}

/* ---- SVG paths -------------------------------------------------------------- */
typedef struct {
    const char *p, *end;
} scan_t;

static void skip_sep(scan_t *s)
{
    while (s->p < s->end && (isspace((unsigned char)*s->p) || *s->p == ',')) s->p++;
}

/* Reads a decimal number ([sign] digits [. digits] [e [sign] digits]) of
 * any length, bounded by the input alone.  A number short enough is handed
 * to strtof as written; a longer one is first rewritten as its first 40
 * significant digits and a decimal exponent (saturated), which is exact to
 * float precision.  Returns 1, 0 (no number here) or −1 (not finite or
 * beyond ±1e7). */
static int read_number(scan_t *s, float *out)
{
    skip_sep(s);
    const char *q = s->p, *start = q;
    int neg = 0;
    if (q < s->end && (*q == '-' || *q == '+')) neg = *q++ == '-';
    const char *int0 = q;
    while (q < s->end && isdigit((unsigned char)*q)) q++;
    const char *int1 = q, *frac0 = q, *frac1 = q;
    if (q < s->end && *q == '.') {
        frac0 = ++q;
        while (q < s->end && isdigit((unsigned char)*q)) q++;
        frac1 = q;
    }
    if (int1 == int0 && frac1 == frac0) return 0;
    long exp10 = 0;
    if (q < s->end && (*q == 'e' || *q == 'E')) {
        const char *e = q + 1;
        int eneg = 0;
        if (e < s->end && (*e == '-' || *e == '+')) eneg = *e++ == '-';
        if (e < s->end && isdigit((unsigned char)*e)) {
            for (; e < s->end && isdigit((unsigned char)*e); e++)
                if (exp10 < 100000) exp10 = exp10 * 10 + (*e - '0');
            if (eneg) exp10 = -exp10;
            q = e;
        }
    }
    char buf[64];
    size_t len = (size_t)(q - start);
    if (len < sizeof buf) {
        memcpy(buf, start, len);
        buf[len] = 0;
    } else {
        /* digits d1 d2 … with the point after the integer part: skip the
         * leading zeros, keep 40 digits, move the rest into the exponent */
        size_t n = 0;
        long point = (long)(int1 - int0);
        buf[n++] = neg ? '-' : '+';
        for (const char *d = int0; d < frac1; d++) {
            if (d == int1) { d = frac0 - 1; continue; }   /* over the '.' */
            if (n == 1 && *d == '0') { point--; continue; }
            if (n < 41) buf[n++] = *d;
        }
        if (n == 1) buf[n++] = '0';
        long e = exp10 + point - (long)(n - 1);
        snprintf(buf + n, sizeof buf - n, "e%ld", e < -200000 ? -200000 : e > 200000 ? 200000 : e);
    }
    float v = strtof(buf, NULL);
    if (!isfinite(v) || fabsf(v) > 1e7f) return -1;
    *out = v;
    s->p = q;
    return 1;
}

static void flatten_cubic(lines_t *l, const float *p0, const float *c1, const float *c2, const float *p3)
{
    float est = hypotf(c1[0] - p0[0], c1[1] - p0[1]) + hypotf(c2[0] - c1[0], c2[1] - c1[1]) +
                hypotf(p3[0] - c2[0], p3[1] - c2[1]);
    int n = (int)(est / 2.0f);
    if (n < 4) n = 4;
    if (n > 64) n = 64;
    for (int i = 1; i <= n; i++) {
        float t = (float)i / (float)n, u = 1 - t;
        float b0 = u * u * u, b1 = 3 * u * u * t, b2 = 3 * u * t * t, b3 = t * t * t;
        lines_point(l, b0 * p0[0] + b1 * c1[0] + b2 * c2[0] + b3 * p3[0],
                    b0 * p0[1] + b1 * c1[1] + b2 * c2[1] + b3 * p3[1]);
    }
}

/* Parses one d attribute into L. */
static int parse_path_d(const char *d, const char *end, const char *name, char *err, size_t errlen)
{
    scan_t s = { d, end };
    float cur[2] = { 0, 0 }, start[2] = { 0, 0 }, ctrl[2] = { 0, 0 };
    char cmd = 0, prev = 0;
    int open = 0;
    for (;;) {
        skip_sep(&s);
        if (s.p >= s.end) break;
        char c = *s.p;
        if (isalpha((unsigned char)c)) {
            cmd = c;
            s.p++;
        } else if (!cmd) {
            snprintf(err, errlen, "The drawing %s has a path that does not start with a command.", name);
            return -1;
        } else if (cmd == 'Z' || cmd == 'z') {
            /* Z takes no numbers, so nothing would consume this: refuse, not loop */
            snprintf(err, errlen, "The drawing %s has a path with something other than a command after Z.", name);
            return -1;
        }
        int rel = islower((unsigned char)cmd);
        char up = (char)toupper((unsigned char)cmd);
        float v[6];
        int need = up == 'M' || up == 'L' || up == 'T' ? 2 : up == 'H' || up == 'V' ? 1 : up == 'C' ? 6
                 : up == 'S' || up == 'Q' ? 4 : up == 'Z' ? 0 : -1;
        if (need < 0) {
            snprintf(err, errlen, "The drawing %s uses the path command '%c', which is not read (M L H V C S Q T Z are).",
                     name, cmd);
            return -1;
        }
        for (int i = 0; i < need; i++) {
            int r = read_number(&s, &v[i]);
            if (r <= 0) {
                snprintf(err, errlen, "The drawing %s has a path command '%c' with a missing or bad number.", name, cmd);
                return -1;
            }
        }
        float ox = rel ? cur[0] : 0, oy = rel ? cur[1] : 0;
        switch (up) {
        case 'M':
            if (open) lines_end(&L);
            cur[0] = v[0] + ox; cur[1] = v[1] + oy;
            start[0] = cur[0]; start[1] = cur[1];
            lines_begin(&L);
            lines_point(&L, cur[0], cur[1]);
            open = 1;
            cmd = rel ? 'l' : 'L';   /* later pairs are lines (SVG rule) */
            break;
        case 'L': case 'H': case 'V':
            if (!open) { lines_begin(&L); lines_point(&L, cur[0], cur[1]); open = 1; }
            if (up == 'L') { cur[0] = v[0] + ox; cur[1] = v[1] + oy; }
            else if (up == 'H') cur[0] = v[0] + ox;
            else cur[1] = v[0] + oy;
            lines_point(&L, cur[0], cur[1]);
            break;
        case 'C': case 'S': case 'Q': case 'T': {
            if (!open) { lines_begin(&L); lines_point(&L, cur[0], cur[1]); open = 1; }
            float c1[2], c2[2], p3[2];
            char pu = (char)toupper((unsigned char)prev);
            if (up == 'C') {
                c1[0] = v[0] + ox; c1[1] = v[1] + oy; c2[0] = v[2] + ox; c2[1] = v[3] + oy;
                p3[0] = v[4] + ox; p3[1] = v[5] + oy;
            } else if (up == 'S') {
                int refl = pu == 'C' || pu == 'S';
                c1[0] = refl ? 2 * cur[0] - ctrl[0] : cur[0];
                c1[1] = refl ? 2 * cur[1] - ctrl[1] : cur[1];
                c2[0] = v[0] + ox; c2[1] = v[1] + oy; p3[0] = v[2] + ox; p3[1] = v[3] + oy;
            } else {
                float q[2];
                if (up == 'Q') { q[0] = v[0] + ox; q[1] = v[1] + oy; p3[0] = v[2] + ox; p3[1] = v[3] + oy; }
                else {
                    int refl = pu == 'Q' || pu == 'T';
                    q[0] = refl ? 2 * cur[0] - ctrl[0] : cur[0];
                    q[1] = refl ? 2 * cur[1] - ctrl[1] : cur[1];
                    p3[0] = v[0] + ox; p3[1] = v[1] + oy;
                }
                /* a quadratic as a cubic */
                c1[0] = cur[0] + 2.0f / 3.0f * (q[0] - cur[0]); c1[1] = cur[1] + 2.0f / 3.0f * (q[1] - cur[1]);
                c2[0] = p3[0] + 2.0f / 3.0f * (q[0] - p3[0]); c2[1] = p3[1] + 2.0f / 3.0f * (q[1] - p3[1]);
                ctrl[0] = q[0]; ctrl[1] = q[1];
            }
            flatten_cubic(&L, cur, c1, c2, p3);
            if (up == 'C' || up == 'S') { ctrl[0] = c2[0]; ctrl[1] = c2[1]; }
            cur[0] = p3[0]; cur[1] = p3[1];
            break;
        }
        case 'Z':
            if (open) { lines_point(&L, start[0], start[1]); lines_end(&L); open = 0; }
            cur[0] = start[0]; cur[1] = start[1];
            break;
        }
        prev = up == 'M' ? 'M' : cmd;
        if (L.overflow) break;
    }
    if (open) lines_end(&L);
    return 0;
}

int tm_sketch_parse_svg(tm_doc_t *doc, const char *data, size_t n, const char *name,
                        char *err, size_t errlen)
{
    L.n_points = L.n_lines = 0;
    L.overflow = 0;
    if (n > TM_SKETCH_MAX_BYTES) {
        snprintf(err, errlen, "The drawing %s is larger than %u bytes.", name, TM_SKETCH_MAX_BYTES);
        return -1;
    }
    const char *p = data, *end = data + n;
    int paths = 0;
    while (p < end) {
        const char *tag = memmem(p, (size_t)(end - p), "<path", 5);
        if (!tag) break;
        const char *close = memchr(tag, '>', (size_t)(end - tag));
        if (!close) {
            snprintf(err, errlen, "The drawing %s has a <path> element that never closes.", name);
            return -1;
        }
        /* the d attribute: ' d="…"' or ' d=\'…\'' inside the tag */
        const char *a = tag + 5;
        const char *d = NULL, *dend = NULL;
        while (a < close) {
            if ((a[0] == ' ' || a[0] == '\t' || a[0] == '\n' || a[0] == '\r') && a + 3 < close && a[1] == 'd' &&
                a[2] == '=' && (a[3] == '"' || a[3] == '\'')) {
                char q = a[3];
                d = a + 4;
                dend = memchr(d, q, (size_t)(close - d));
                break;
            }
            a++;
        }
        if (d && dend) {
            if (parse_path_d(d, dend, name, err, errlen) != 0) return -1;
            paths++;
        }
        p = close + 1;
    }
    if (!paths) {
        snprintf(err, errlen, "The drawing %s has no <path d=\"...\"> element.", name);
        return -1;
    }
    return lines_commit(&L, doc, name, err, errlen);
}

/* ---- Quick, Draw! ndjson ---------------------------------------------------- */
/* Reads one JSON number array [a, b, …] at s; returns the count or −1. */
static int read_array(scan_t *s, float *out, int max)
{
    skip_sep(s);
    if (s->p >= s->end || *s->p != '[') return -1;
    s->p++;
    int n = 0;
    for (;;) {
        skip_sep(s);
        if (s->p < s->end && *s->p == ']') { s->p++; return n; }
        float v;
        if (n >= max || read_number(s, &v) <= 0) return -1;
        out[n++] = v;
    }
}

int tm_sketch_parse_ndjson(tm_doc_t *doc, const char *data, size_t n, int line, const char *name,
                           char *err, size_t errlen)
{
    static float xs[4096], ys[4096];
    L.n_points = L.n_lines = 0;
    L.overflow = 0;
    if (n > TM_SKETCH_MAX_BYTES) {
        snprintf(err, errlen, "The drawing %s is larger than %u bytes.", name, TM_SKETCH_MAX_BYTES);
        return -1;
    }
    /* find the wanted line */
    const char *p = data, *end = data + n;
    int at = 0, lineno = 1;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end;
        int blank = 1;
        for (const char *q = p; q < le; q++) if (!isspace((unsigned char)*q)) blank = 0;
        if (!blank && at++ == line) { end = le; break; }
        p = nl ? nl + 1 : end;
        lineno++;
    }
    if (p >= end) {
        snprintf(err, errlen, "The drawing %s has no drawing number %d (it has %d).", name, line, at);
        return -1;
    }
    const char *dr = memmem(p, (size_t)(end - p), "\"drawing\"", 9);
    if (!dr) {
        snprintf(err, errlen, "%s:%d: no \"drawing\" in this line (is it Quick, Draw! simplified ndjson?).", name, lineno);
        return -1;
    }
    scan_t s = { dr + 9, end };
    skip_sep(&s);
    if (s.p >= s.end || *s.p != ':') goto bad;
    s.p++;
    skip_sep(&s);
    if (s.p >= s.end || *s.p != '[') goto bad;
    s.p++;
    for (;;) {
        skip_sep(&s);
        if (s.p < s.end && *s.p == ']') break;
        if (s.p >= s.end || *s.p != '[') goto bad;
        s.p++;
        int nx = read_array(&s, xs, 4096), ny;
        skip_sep(&s);
        ny = read_array(&s, ys, 4096);
        /* a third array (time) may follow in the raw format: skipped */
        skip_sep(&s);
        if (s.p < s.end && *s.p == '[') {
            static float ts[4096];
            if (read_array(&s, ts, 4096) < 0) goto bad;
            skip_sep(&s);
        }
        if (nx < 1 || nx != ny || s.p >= s.end || *s.p != ']') goto bad;
        s.p++;
        lines_begin(&L);
        for (int i = 0; i < nx; i++) lines_point(&L, xs[i], ys[i]);
        lines_end(&L);
        if (L.overflow) break;
    }
    return lines_commit(&L, doc, name, err, errlen);
bad:
    snprintf(err, errlen, "%s:%d: the \"drawing\" is not a list of [[x...], [y...]] strokes.", name, lineno);
    return -1;
}
