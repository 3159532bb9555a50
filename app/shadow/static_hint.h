/* static_hint.h — the static pose hint engine (design §4.1, ShadowDraw
 * [Lee, Zitnick, Cohen 2011] as the TraceMove paper uses it).
 *
 * From the query image (the canvas at 300×300) it finds the database
 * figures whose patches share the sketch's BICE min-hash sketches at
 * translations within ±TM_STATIC_HINT_VOTE_REACH px (a figure is matched where it
 * is drawn), aligns the best TM_STATIC_HINT_TOP to the strokes and blends them
 * into the shadow, an 8-bit 300×300 image whose strongest lines reach the
 * shadow strength, plus the blended 2D pose of those with a known pose.
 * Updates are incremental (only what a stroke changed is redone) and run
 * as a queue of budgeted work items, so a slice of TM_STATIC_HINT_SLICE_UNITS fits
 * a third of a 60 Hz frame on a Cortex-A53 (design §8).
 *
 * Limits: databases of at most TM_STATIC_HINT_MAX_IMAGES figures; when the vote
 * table fills, votes are dropped and TM_STATIC_HINT_VOTES_FULL reported until the
 * next update rebuilds it.  Memory: everything lives in the caller's
 * tm_static_hint_t (≈ 29 MB with the defaults of tm_config.h), allocated
 * once at start-up; nothing here calls malloc.  The state and its fields
 * are described in static_hint_state.h, the algorithm in the .c files:
 * static_hint.c (set-up, work queue, results), hint_query.c (query image,
 * edge map, patch histograms, sketches), hint_votes.c (vote table, pair
 * counting, voting), hint_rank.c (ranking, rescoring), hint_blend.c
 * (alignment, blending, pose).
 *
 * Depends on edgemap, bice, minhash, hintdb, doc and render (query image). */
#ifndef TM_STATIC_HINT_H
#define TM_STATIC_HINT_H

#include <stdint.h>
#include "tm_config.h"

#include "bice.h"
#include "doc/doc.h"
#include "edgemap.h"
#include "hintdb.h"
#include "minhash.h"

#define TM_STATIC_HINT_SIZE      TM_EDGE_SIZE                     /* 300 */
#define TM_STATIC_HINT_PIXELS    TM_EDGE_PIXELS
#define TM_STATIC_HINT_BIN_PX    15                               /* translation bin */
#define TM_STATIC_HINT_TBINS     (2 * (TM_EDGE_SIZE - TM_BICE_PATCH) / TM_STATIC_HINT_BIN_PX + 1) /* 33 */
/* Document units → query pixels (design §4.1: 600 → 300). */
#define TM_STATIC_HINT_DOC_SCALE ((float)TM_STATIC_HINT_SIZE / TM_DOC_SIZE)

/* The most units any single work item costs; a budget at least this large
 * is never exceeded by a slice. */
#define TM_STATIC_HINT_ITEM_MAX_UNITS 3000

/* ---- variants ------------------------------------------------------------- */
enum {
    /* The paper's method throughout: no stop-list (every posting list is
     * visited, however long), votes weighted by the plain count of matching
     * sketches (uncapped), the top by votes (no rescoring), no prior in the
     * agreement map. */
    TM_STATIC_HINT_FLAG_PAPER = 1u << 0,
    /* Alignment off: every image at its voting translation (eval only). */
    TM_STATIC_HINT_FLAG_NO_ALIGN = 1u << 1,
    /* The hashed pair counter whatever the database size (tests). */
    TM_STATIC_HINT_FLAG_PAIR_HASH = 1u << 2,
    /* No rescoring: the top are the best by index votes (eval). */
    TM_STATIC_HINT_FLAG_NO_RESCORE = 1u << 3,
    /* Votes at every translation, however far (the unbounded variant, for
     * comparison): by default a database patch votes only within
     * tm_static_hint_params_t.vote_reach of the query patch (design §4.1). */
    TM_STATIC_HINT_FLAG_ANY_OFFSET = 1u << 4,
    /* The paper's blend under the default engine (comparison): weights
     * linear in the votes, the sum times its own blur, scaled to its
     * maximum (hint_blend.c). */
    TM_STATIC_HINT_FLAG_PRODUCT_BLEND = 1u << 5,
};

typedef struct {
    unsigned flags;
    uint32_t list_cap;        /* stop-list length (ignored with FLAG_PAPER)   */
    uint32_t match_cap;       /* vote weight cap (ignored with FLAG_PAPER)    */
    uint32_t match_min;       /* fewer shared sketches cast no vote (ignored
                                 with FLAG_PAPER)                             */
    uint32_t vote_capacity;   /* ≤ TM_STATIC_HINT_VOTE_CAP, a power of two (tests)   */
    uint32_t vote_reach;      /* px: votes only for translations within this
                                 in x and y (ignored with FLAG_ANY_OFFSET)    */
    uint32_t agree_prior;     /* ≥ 1: a match's lines where nothing is drawn
                                 near weigh 1/agree_prior of where it agrees
                                 with the strokes (ignored with FLAG_PAPER:
                                 1)                                          */
    uint32_t shadow_strength; /* 0..255: the level the shadow's strongest
                                 lines reach in tm_static_hint_image (the display
                                 strength; the station's setting)            */
} tm_static_hint_params_t;

typedef enum {
    TM_STATIC_HINT_OK = 0,
    TM_STATIC_HINT_VOTES_FULL,       /* the vote table filled: the hint is partial   */
    TM_STATIC_HINT_NO_DB,            /* no database, or one with too many images     */
} tm_static_hint_status_t;

/* One of the top matches.  Translation convention: a database pixel p shows
 * the query pixel p − (tx, ty); after alignment, p − (ax, ay). */
typedef struct {
    uint32_t image;           /* database image id                            */
    int32_t score;            /* votes in its best translation bin            */
    int tx, ty;               /* voting translation, query pixels             */
    int ax, ay;               /* aligned translation, query pixels            */
    float align_score;        /* orientation-weighted correlation, 0..1       */
    float weight;             /* global weight in the blend                   */
} tm_static_hint_match_t;

typedef struct {
    uint32_t patches_described, patches_revoted, postings_visited;
    uint32_t pixels_folded;   /* changed edge pixels folded into histograms  */
    uint32_t pairs_counted;   /* database patches whose shared sketches were
                                 counted, summed over query patches          */
    uint32_t votes_cast;      /* changes made to the vote table              */
    uint32_t lists_stopped, pair_overflows, votes_dropped, rebuilds;
    uint32_t slices, last_slice_units, max_slice_units;
    uint32_t votes_used;      /* occupied vote slots                          */
    uint32_t candidates_rescored;
    uint32_t hot_listed;      /* slots on the hot list after ranking           */
} tm_static_hint_stats_t;

/* The engine's state, tm_static_hint_t: callers allocate it (by value). */
#include "static_hint_state.h"

/* ---- life ----------------------------------------------------------------- */
void tm_static_hint_params_default(tm_static_hint_params_t *p);
/* Sets up the engine for db (which must stay open).  params NULL = default.
 * Returns TM_STATIC_HINT_OK or TM_STATIC_HINT_NO_DB (db NULL or > TM_STATIC_HINT_MAX_IMAGES
 * images: the engine then stays idle and gives no hint). */
tm_static_hint_status_t tm_static_hint_init(tm_static_hint_t *h, const tm_db_t *db,
                              const tm_static_hint_params_t *params);
/* Forgets the query (a blank canvas, no votes, no hint). */
void tm_static_hint_reset(tm_static_hint_t *h);

/* ---- updates -------------------------------------------------------------- */
/* The query image changed inside `dirty` (query pixels; grey is the whole
 * current 300×300 query image, 255 = paper, and is copied).  Schedules the
 * update; an update already running is merged.  Cheap: no work is done. */
void tm_static_hint_begin_update(tm_static_hint_t *h, const uint8_t *grey,
                          tm_box_t dirty);
/* Runs queued work items until `budget_units` would be exceeded (at least
 * one item runs).  Returns 1 when the hint is complete, 0 when work is left. */
int tm_static_hint_step(tm_static_hint_t *h, uint32_t budget_units);
/* Runs everything queued (tests, the CLI). */
void tm_static_hint_finish(tm_static_hint_t *h);
static inline int tm_static_hint_busy(const tm_static_hint_t *h) { return h->busy; }

/* ---- results (valid when not busy) ---------------------------------------- */
/* The shadow, 300×300, 0 = nothing .. shadow_strength = strongest; NULL
 * when there is no hint (blank canvas or no match). */
const uint8_t *tm_static_hint_image(const tm_static_hint_t *h);
int tm_static_hint_top(const tm_static_hint_t *h, const tm_static_hint_match_t **out);
/* Blended 2D pose of the top matches whose pose is known, in document units
 * (joints of skeleton.h); returns 0 when none is known. */
int tm_static_hint_pose(const tm_static_hint_t *h, float joints[TM_DB_POSE_JOINTS][2]);
static inline tm_static_hint_status_t tm_static_hint_status(const tm_static_hint_t *h) { return h->status; }
static inline const tm_static_hint_stats_t *tm_static_hint_stats(const tm_static_hint_t *h) { return &h->stats; }

/* Votes for image in translation bin (bx, by) (tests, eval); bins are
 * (t + 240) / 15 for t = database − query position. */
int32_t tm_static_hint_vote(const tm_static_hint_t *h, uint32_t image, int bx, int by);
/* The exact vote of image in bin (bx, by), from the database's patch
 * sketches: what the bin would hold without a stop-list (rescoring; 0
 * without patch sketches). */
int32_t tm_static_hint_rescore_bin(const tm_static_hint_t *h, uint32_t image, int bx, int by);
/* 1 when both engines hold exactly the same non-zero votes. */
int tm_static_hint_votes_equal(const tm_static_hint_t *a, const tm_static_hint_t *b);
/* Visits every non-zero vote (tests). */
void tm_static_hint_votes_each(const tm_static_hint_t *h,
                        void (*fn)(void *ctx, uint32_t image, int bx, int by, int32_t v),
                        void *ctx);

/* ---- the query image ------------------------------------------------------ */
/* Renders the strokes of frame into out (300×300, 255 = paper, 0 = ink),
 * document units scaled by TM_STATIC_HINT_DOC_SCALE. */
void tm_static_hint_render_query(const tm_doc_t *doc, const tm_frame_t *frame,
                          uint8_t out[TM_STATIC_HINT_PIXELS]);
/* The same, only inside rect (query pixels); pixels outside are kept. */
void tm_static_hint_render_query_rect(const tm_doc_t *doc, const tm_frame_t *frame,
                               tm_box_t rect, uint8_t out[TM_STATIC_HINT_PIXELS]);
/* Query-pixel rectangle of a document box (x0, y0, x1, y1), padded by 2 px
 * for anti-aliasing; clipped to the image. */
tm_box_t tm_static_hint_rect_from_doc(const float bbox[4]);

#endif
