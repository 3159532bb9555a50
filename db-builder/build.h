/* build.h — the `tracemove-db build` pipeline: a list of sources, each
 * turned into figure images, each image described (app/hintdb.c's
 * tm_db_describe_image: the same descriptor code the app queries with) and
 * streamed into the database writer.
 *
 * A source is a kind and a path.  Today: folders of edge images
 * (TM_SOURCE_EDGES, the authors' 300×300 dark-edges-on-white PNGs or any
 * PNG, fitted to 300×300).  Motion-capture clips, mannequin figures and the
 * OpenCV video path add kinds here; each kind only has to produce grey
 * images (with a pose when known) through build_emit_image().
 *
 * Builder-only; allocates.  Depends on app/hintdb.h, png_io.h. */
#ifndef TM_DB_BUILD_H
#define TM_DB_BUILD_H

#include <stdint.h>

typedef enum {
    TM_SOURCE_EDGES = 1,          /* folder of edge-image PNGs */
} tm_source_kind_t;

typedef struct {
    tm_source_kind_t kind;
    const char *path;
} tm_source_t;

#define TM_BUILD_MAX_SOURCES 64

typedef struct {
    const char *out_path;
    tm_source_t sources[TM_BUILD_MAX_SOURCES];
    int source_count;
    int mirror;                   /* also add each figure mirrored left↔right */
    double thin;                  /* near-duplicate threshold (mean |Δ| of a
                                     30×30 thumbnail, grey levels); 0 = off */
    int limit;                    /* at most this many images per source; 0 = all */
    unsigned fps;
    int quiet;
} tm_build_options_t;

/* Runs the build; 0 on success, else prints one line to stderr and
 * returns 1. */
int build_run(const tm_build_options_t *opt);

#endif
