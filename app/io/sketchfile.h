/* sketchfile.h — drawings from outside turned into document strokes, for
 * the headless `tracemove hint` and the evaluations: SVG path files and
 * Quick, Draw! ndjson lines (the simplified format: strokes as [[x…],[y…]]
 * in 0–255).  Every reader validates before it trusts (bounded sizes,
 * finite numbers, a one-line error naming the file), and fits the drawing
 * into the canvas (its bounding box scaled to 80 % of the canvas, centred),
 * as a person would draw it on the station.
 *
 * SVG: the d attribute of every <path> element; commands M L H V C S Q T Z
 * and their relative forms; curves flattened to samples 2 units apart.
 * Transforms, arcs (A) and other elements are not read (an A command is an
 * error naming it).  Strokes go into the document's current frame. */
#ifndef TM_SKETCHFILE_H
#define TM_SKETCHFILE_H

#include <stddef.h>
#include "doc/doc.h"

#define TM_SKETCH_MAX_BYTES (4u << 20)
#define TM_SKETCH_MAX_POINTS 200000

/* Returns the number of strokes added (> 0), or −1 with a sentence in err. */
int tm_sketch_parse_svg(tm_doc_t *doc, const char *data, size_t n, const char *name,
                        char *err, size_t errlen);
/* line: which drawing of the file (0 = first non-empty line). */
int tm_sketch_parse_ndjson(tm_doc_t *doc, const char *data, size_t n, int line, const char *name,
                           char *err, size_t errlen);

#endif
