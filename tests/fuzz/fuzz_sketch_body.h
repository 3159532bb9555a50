/* fuzz_sketch_body.h — the one body of the two sketch-reader fuzz targets
 * (fuzz_sketch_svg.c, fuzz_sketch_ndjson.c), which read drawings made
 * elsewhere for the headless CLI (app/io/sketchfile.c).  Whatever the
 * bytes, the reader either adds strokes that lie inside the canvas (it fits
 * the drawing to 80 % of it) to a document that stays consistent, or
 * refuses with a sentence naming the file and leaves the document
 * consistent.
 *
 * The including file defines, before including this header:
 *   FUZZ_SKETCH_NAME                the file name the reader is given
 *   FUZZ_SKETCH_PARSE(doc, d, n, name, err, len)
 *                                   the reader call, returning its result
 * and nothing else: this defines LLVMFuzzerTestOneInput (linked with
 * libFuzzer, or with tests/fuzz/replay_main.c in the plain build). */
#ifndef FUZZ_SKETCH_BODY_H
#define FUZZ_SKETCH_BODY_H

#if !defined(FUZZ_SKETCH_NAME) || !defined(FUZZ_SKETCH_PARSE)
#error "define FUZZ_SKETCH_NAME and FUZZ_SKETCH_PARSE before including fuzz_sketch_body.h"
#endif

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "doc/doc.h"
#include "io/sketchfile.h"

static tm_doc_t doc;   /* ~40 MB: static, initialised per input */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[400], why[256];
    err[0] = 0;
    tm_doc_init(&doc);
    int n = FUZZ_SKETCH_PARSE(&doc, (const char *)data, size, FUZZ_SKETCH_NAME, err, sizeof err);
    if (n == 0 || n < -1) abort();
    if (n < 0 && !strstr(err, FUZZ_SKETCH_NAME)) abort();
    if (tm_doc_check(&doc, why, sizeof why) != 0) abort();
    const tm_frame_t *f = tm_doc_frame_at_c(&doc, doc.cur);
    if (n > 0 && f->n == 0) abort();
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&doc, f->strokes[i]);
        if (!s) abort();
        const tm_sample_t *p = tm_doc_stroke_samples(&doc, s);
        for (uint32_t k = 0; k < s->n_samples; k++)
            if (!isfinite(p[k].x) || !isfinite(p[k].y) || p[k].x < -1 || p[k].y < -1 ||
                p[k].x > TM_DOC_SIZE + 1 || p[k].y > TM_DOC_SIZE + 1)
                abort();
    }
    return 0;
}

#endif
