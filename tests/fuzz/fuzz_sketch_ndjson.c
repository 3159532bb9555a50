/* fuzz_sketch_ndjson.c — libFuzzer target for the Quick, Draw! ndjson
 * reader of the headless CLI (tm_sketch_parse_ndjson, the first drawing of
 * the input); seeds in corpus/sketch_ndjson/.  The body and what it checks
 * are fuzz_sketch_body.h. */
#define FUZZ_SKETCH_NAME "fuzz.ndjson"
#define FUZZ_SKETCH_PARSE(doc, d, n, name, err, len) tm_sketch_parse_ndjson(doc, d, n, 0, name, err, len)
#include "fuzz_sketch_body.h"
