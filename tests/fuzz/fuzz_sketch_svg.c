/* fuzz_sketch_svg.c — libFuzzer target for the SVG path reader of the
 * headless CLI (tm_sketch_parse_svg); seeds in corpus/sketch_svg/.  The
 * body and what it checks are fuzz_sketch_body.h. */
#define FUZZ_SKETCH_NAME "fuzz.svg"
#define FUZZ_SKETCH_PARSE(doc, d, n, name, err, len) tm_sketch_parse_svg(doc, d, n, name, err, len)
#include "fuzz_sketch_body.h"
