/* build.h — the `tracemove-db build` pipeline: a list of sources, each
 * turned into motion clips and/or figure images, each image described
 * (shadow/hintdb.h's tm_db_describe_image: the same descriptor code the app
 * queries with) and streamed into the database writer.
 *
 * Sources, in the order given:
 *   TM_SOURCE_EDGES   a folder of edge-image PNGs (fitted to 300×300);
 *                     with person_only, each image's person alone
 *                     (person_cv.h, sequences by file name)
 *   TM_SOURCE_BVH     a BVH clip "FILE[:LABEL[:T0:T1]]" (mocap.h)
 *   TM_SOURCE_PLANAR  the authors' planar format "FILE[:LABEL]"
 *   TM_SOURCE_CLIPS   a clips file listing BVH/planar clips
 *   TM_SOURCE_INDEX   a motion index (index.tsv): every clip it lists, with
 *                     its label, from the lead-in rule's start (mocap.h)
 *   TM_SOURCE_VIDEO   a video: figures cut by OpenCV (video_cv.h; only
 *                     when built with TM_HAVE_OPENCV)
 *
 * Order of the output (what makes builds reproducible and shards
 * mergeable): first every clip of every motion source, each followed by
 * its mirror image; then the figures, source by source — for a motion
 * source, mannequins (mannequin.h) clip by clip, view by view, frame by
 * frame, each followed by its mirror image when mirroring.
 *
 * Work: figures are produced in batches; the expensive part (reading or
 * rendering, edge map, descriptors) runs on `workers` threads and the
 * results are committed in order by the main thread, so the file does not
 * depend on the worker count.  Memory is bounded by the batch, the
 * writer's buffers (hintdb.h) and the loaded motion files.
 *
 * Shards: with shard_count N > 1 the build keeps every clip but only the
 * figures whose position in the figure sequence falls in the shard's
 * contiguous slice; `tracemove-db merge` of the N shards in order equals
 * the direct build byte for byte (except with --thin on image folders or
 * videos, whose thinning chain restarts at a shard boundary).
 *
 * Builder-only; allocates.  Depends on app/shadow/hintdb.h, mocap.h, mannequin.h,
 * png_io.h, pthreads. */
#ifndef TM_DB_BUILD_H
#define TM_DB_BUILD_H

#include <stdint.h>

#include "io/motion_prep.h"

typedef enum {
    TM_SOURCE_EDGES = 1,          /* folder of edge-image PNGs */
    TM_SOURCE_BVH,
    TM_SOURCE_PLANAR,
    TM_SOURCE_CLIPS,
    TM_SOURCE_VIDEO,
    TM_SOURCE_INDEX,
} tm_source_kind_t;

typedef struct {
    tm_source_kind_t kind;
    const char *path;             /* folder, file, or clip spec */
} tm_source_t;

#define TM_BUILD_MAX_SOURCES 256
#define TM_BUILD_MAX_WORKERS 64

typedef struct {
    const char *out_path;
    tm_source_t sources[TM_BUILD_MAX_SOURCES];
    int source_count;
    int mirror;                   /* also add each figure mirrored left↔right */
    double thin;                  /* near-duplicate threshold for images and
                                     video (mean |Δ| of a 30×30 thumbnail,
                                     grey levels); 0 = off */
    int limit;                    /* at most the first N figures of each source
                                     (before thinning); 0 = all */
    unsigned fps;
    int views;                    /* clip projection views (default 8) */
    int mannequins;               /* render mannequins from the clips */
    int mannequin_step;           /* every Nth animation frame (default 2) */
    float mannequin_views[TM_MOTION_MAX_VIEWS];   /* yaw degrees */
    int mannequin_view_count;     /* 0: every clip view */
    double mannequin_thin;        /* drop a frame whose normalised pose moved
                                     less than this (mean joint distance, px)
                                     since the last kept one; 0 = off */
    double distinct_poses;        /* keep a pose only when its mean joint
                                     distance (px) to every pose kept so far
                                     of its source and view is at least
                                     this; 0 = off */
    int person_only;              /* image folders: keep only the person's
                                     edges (person_cv.h; needs OpenCV) */
    int stick_figures;            /* also draw every mannequin pose as a
                                     stick figure (mannequin.h) */
    int video_step;               /* video: every Nth frame (0: default) */
    int workers;                  /* threads; 0 = one per CPU */
    int shard_index, shard_count; /* build slice shard_index of shard_count */
    unsigned run_pairs;           /* writer spill threshold; 0 = default */
    int quiet;
} tm_build_options_t;

/* Runs the build; 0 on success, else prints one line to stderr and
 * returns 1. */
int build_run(const tm_build_options_t *opt);

/* `tracemove-db merge`: combines databases (shards) in order; 0 ok. */
int build_merge(const char *out_path, const char *const *inputs, int n, int quiet);

#endif
