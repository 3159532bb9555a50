/* fuzz_sketch_ndjson.c — libFuzzer target for the Quick, Draw! ndjson reader of the
 * headless CLI (app/sketchfile.c tm_sketch_parse_ndjson), which reads drawings
 * made elsewhere.  Whatever the bytes, the reader either adds strokes that
 * lie inside the canvas (it fits the drawing to 80 % of it) to a document
 * that stays consistent, or refuses with a sentence naming the file and
 * leaves the document consistent.  Builds without libFuzzer through
 * tests/fuzz/replay_main.c. */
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
    int n = tm_sketch_parse_ndjson(&doc, (const char *)data, size, 0, "fuzz.ndjson", err, sizeof err);
    if (n == 0 || n < -1) abort();
    if (n < 0 && !strstr(err, "fuzz.ndjson")) abort();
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
