/* eraser.c — the eraser end of the pen on the current frame: a disc cuts
 * the strokes it touches, the covered parts go and the rest stay as new
 * strokes (same width and bone) in the old stroke's place in the frame.
 * One gesture (begin, erase at each pen position, end) is one undo step.
 * Limits: a stroke splits into at most 32 pieces per pen position; on a
 * full pool or frame the stroke is left whole and the status says which.
 * Nothing here allocates (pieces are built in doc->scratch).  Depends on
 * doc.c (strokes, frames) and undo.c (the gesture's undo step). */
#include "doc_internal.h"

#include <math.h>
#include <string.h>

void tm_doc_erase_begin(tm_doc_t *doc)
{
    if (doc->drawing) return;
    tm_doc_change_begin(doc, doc->cur);
}

void tm_doc_erase_end(tm_doc_t *doc) { tm_doc_change_end(doc); }

static int disc_hits_box(const float *bb, float x, float y, float r)
{
    float cx = x < bb[0] ? bb[0] : x > bb[2] ? bb[2] : x;
    float cy = y < bb[1] ? bb[1] : y > bb[3] ? bb[3] : y;
    return (cx - x) * (cx - x) + (cy - y) * (cy - y) <= r * r;
}

static tm_sample_t lerp_sample(tm_sample_t a, tm_sample_t b, float t)
{
    tm_sample_t s = { a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t,
                      a.p + (b.p - a.p) * t, a.t + (uint32_t)((float)(b.t - a.t) * t) };
    return s;
}

/* Parameter in (0,1) where the segment a→b crosses the circle, entering
 * (sign -1: the root nearer a) or leaving (+1). */
static float circle_cross(tm_sample_t a, tm_sample_t b, float x, float y, float r, int sign)
{
    float dx = b.x - a.x, dy = b.y - a.y, fx = a.x - x, fy = a.y - y;
    float A = dx * dx + dy * dy, B = 2 * (fx * dx + fy * dy), C = fx * fx + fy * fy - r * r;
    float disc = B * B - 4 * A * C;
    if (A <= 0 || disc < 0) return 0.5f;
    float sq = sqrtf(disc);
    float t = (-B + sign * sq) / (2 * A);
    return t < 0 ? 0 : t > 1 ? 1 : t;
}

/* Cuts one stroke by the disc; writes the kept pieces as new strokes into
 * out[] (at most max).  Returns the number of pieces, or -1 on a full pool
 * (then nothing changed). */
static int erase_stroke(tm_doc_t *doc, const tm_stroke_t *s, float x, float y, float r,
                        tm_stroke_id_t *out, int max, tm_doc_status_t *status)
{
    const tm_sample_t *p = doc->samples + s->sample_off;
    const uint32_t n = s->n_samples;
    float r_ink = r + s->width * 0.25f;  /* the disc erases ink it touches */
    float r2 = r_ink * r_ink;
    int pieces = 0;
    uint32_t i = 0;
    tm_sample_t *buf = doc->scratch;
    while (i < n) {
        /* skip samples inside the disc */
        while (i < n && (p[i].x - x) * (p[i].x - x) + (p[i].y - y) * (p[i].y - y) <= r2) i++;
        if (i >= n) break;
        uint32_t m = 0;
        if (i > 0) buf[m++] = lerp_sample(p[i - 1], p[i], circle_cross(p[i - 1], p[i], x, y, r_ink, +1));
        while (i < n && (p[i].x - x) * (p[i].x - x) + (p[i].y - y) * (p[i].y - y) > r2) {
            if (m < TM_MAX_STROKE_SAMPLES - 1) buf[m++] = p[i];
            i++;
        }
        if (i < n) buf[m++] = lerp_sample(p[i - 1], p[i], circle_cross(p[i - 1], p[i], x, y, r_ink, -1));
        float len = 0;
        for (uint32_t k = 1; k < m; k++)
            len += hypotf(buf[k].x - buf[k - 1].x, buf[k].y - buf[k - 1].y);
        if (m >= 2 && len >= 0.5f) {
            if (pieces >= max) break;
            /* buf is doc scratch; tm_doc_stroke_create copies from it */
            tm_doc_status_t st = tm_doc_stroke_create(doc, buf, m, NULL, 0, s->width, &out[pieces]);
            if (st != TM_DOC_OK) {
                for (int k = 0; k < pieces; k++) {
                    tm_stroke_t *q = tm_doc_stroke(doc, out[k]);
                    if (q && q->refs == 0) doc_stroke_free(doc, (uint16_t)ID_SLOT(out[k]));
                }
                *status = st;
                return -1;
            }
            tm_doc_stroke(doc, out[pieces])->bone = s->bone;
            pieces++;
            p = doc->samples + s->sample_off;  /* the arena may have moved */
        }
    }
    return pieces;
}

int tm_doc_erase_at(tm_doc_t *doc, float x, float y, float r, float bbox[4],
                    tm_doc_status_t *status)
{
    *status = TM_DOC_OK;
    if (!doc->change_open) return 0;
    tm_frame_t *f = tm_doc_frame_at(doc, doc->cur);
    int touched = 0;
    bbox[0] = bbox[1] = INFINITY;
    bbox[2] = bbox[3] = -INFINITY;
    for (uint32_t i = 0; i < f->n; i++) {
        tm_stroke_t *s = tm_doc_stroke(doc, f->strokes[i]);
        if (!s || !disc_hits_box(s->bbox, x, y, r + s->width)) continue;
        /* Does the disc touch this stroke's ink at all? */
        const tm_sample_t *p = doc->samples + s->sample_off;
        float rr = (r + s->width * 0.25f) * (r + s->width * 0.25f);
        uint32_t k;
        for (k = 0; k < s->n_samples; k++)
            if ((p[k].x - x) * (p[k].x - x) + (p[k].y - y) * (p[k].y - y) <= rr) break;
        if (k == s->n_samples) continue;
        tm_stroke_id_t pieces[32];
        int np = erase_stroke(doc, s, x, y, r, pieces, 32, status);
        if (np < 0) return touched;
        s = tm_doc_stroke(doc, f->strokes[i]);  /* the arena may have moved */
        for (int c = 0; c < 4; c++)
            bbox[c] = c < 2 ? fminf(bbox[c], s->bbox[c]) : fmaxf(bbox[c], s->bbox[c]);
        if (f->n - 1 + (uint32_t)np > TM_MAX_FRAME_STROKES) {
            for (int c = 0; c < np; c++) doc_stroke_free(doc, (uint16_t)ID_SLOT(pieces[c]));
            *status = doc->last_full = TM_DOC_FULL_FRAME;
            return touched;
        }
        /* Replace the stroke by its pieces, in place, keeping the order. */
        tm_stroke_id_t old = f->strokes[i];
        memmove(f->strokes + i + np, f->strokes + i + 1, (f->n - i - 1) * sizeof f->strokes[0]);
        for (int c = 0; c < np; c++) {
            f->strokes[i + c] = pieces[c];
            doc_stroke_ref(doc, pieces[c]);
        }
        f->n = (uint16_t)(f->n - 1 + np);
        doc_stroke_unref(doc, old);
        i += (uint32_t)np;
        i--;  /* the loop's i++ moves past the last piece */
        touched = 1;
        f->version++;
        doc->changes++;
    }
    return touched;
}
