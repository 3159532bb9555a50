/* static_hint.h — the static pose hint engine (design §4.1, ShadowDraw
 * [Lee, Zitnick, Cohen 2011] as the TraceMove paper uses it).
 *
 * The canvas, rendered to the 300×300 query image, is cut into 60×60
 * patches on a 15 px grid; every patch holding strokes (≥ 1 % edge pixels)
 * is described with the SAME BICE + min-hash code the database builder used
 * (edgemap.h, bice.h, minhash.h), its 20 sketches are looked up in the 20
 * inverted tables of the mmapped database (hintdb.h), and every database
 * patch found votes for its image, weighted by how many sketches matched
 * (capped), in the bin of the translation between query and database patch
 * (15 px bins).  An image scores its best bin.  Posting lists longer than
 * the stop-list cap are skipped by voting; the best TM_HINT_CANDIDATES
 * images by votes are then rescored exactly from the database's patch
 * sketches (hintdb.h), which counts the skipped lists too, and the top 10
 * by that score are aligned to the
 * sketch, weighted locally (agreement map) and globally (vote score),
 * summed, and the sum is multiplied by its own strongly blurred copy — the
 * shadow, 8-bit 300×300 (design §4.1).  For figures with a known pose the
 * blended 2D pose of the top matches is returned in document units (for the
 * moving hint's proposed skeleton, design §4.2).
 *
 * Incremental and budgeted (design §8): after a stroke, only the edge map
 * inside the stroke's rectangle is recomputed; each edge pixel that changed
 * is taken out of, and put back into, the histograms of the ≤ 16 query
 * patches that hold it (bice.h), the patches it touched are described again
 * from their histograms, and each re-described patch's old votes are
 * subtracted and its new ones added (votes are integers, so an undo
 * restores them exactly).  The
 * work is a queue of small items; tm_hint_step runs items until a budget of
 * work units is spent.  One unit is calibrated to about 1,000 aarch64
 * instructions (tests/bench/arm-insns-static-hint.sh measures it), so a
 * slice of TM_HINT_SLICE_UNITS stays inside a third of a 60 Hz frame on a
 * Cortex-A53.
 *
 * Memory: everything lives in the caller's tm_static_hint_t (≈ 29 MB with
 * the defaults of tm_config.h: 10.6 MB the direct pair counter, of which a
 * database touches 162 bytes per figure, 8 MB the vote table), allocated
 * once at start-up; nothing here calls malloc.  Per query patch it keeps
 * the coarse BICE histogram (bice.h), so a stroke costs the pixels it
 * changed, not the patches it touched.  The vote accumulator is a
 * fixed-capacity table of (image, translation bin): a slot per pair when
 * the database is small enough (≤ 962 figures), else open addressing;
 * when it fills, further votes are dropped, the condition is reported
 * (TM_HINT_VOTES_FULL) and the next update rebuilds the table from the
 * stored sketches.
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

/* ---- capacities and parameters (to move to tm_config.h) ----------------- */
#ifndef TM_HINT_LIST_CAP
#define TM_HINT_LIST_CAP 250           /* stop-list: longer posting lists are
                                          skipped by voting (uninformative,
                                          and they would make cost grow with
                                          the db); rescoring counts them     */
#endif
#ifndef TM_HINT_MATCH_CAP
#define TM_HINT_MATCH_CAP 6            /* a patch pair votes min(matched
                                          sketches, cap)                      */
#endif
#ifndef TM_HINT_MATCH_MIN
#define TM_HINT_MATCH_MIN 1            /* … if it shares at least this many   */
#endif

#define TM_HINT_SIZE      TM_EDGE_SIZE                     /* 300 */
#define TM_HINT_PIXELS    TM_EDGE_PIXELS
#define TM_HINT_QGRID     TM_BICE_QUERY_GRID               /* 17  */
#define TM_HINT_QPATCHES  (TM_HINT_QGRID * TM_HINT_QGRID)  /* 289 */
#define TM_HINT_BIN_PX    15                               /* translation bin */
#define TM_HINT_TBINS     (2 * (TM_EDGE_SIZE - TM_BICE_PATCH) / TM_HINT_BIN_PX + 1) /* 33 */
#define TM_HINT_VOTE_CAP  (1u << TM_HINT_VOTE_BITS)
#define TM_HINT_PAIR_CAP  (1u << TM_HINT_PAIR_BITS)
/* Alignment works at half resolution (the authors used 160×160; 150 is
 * exactly half of 300, so no resampling error), searching ±15 px there in x
 * then in y, as the authors do. */
#define TM_HINT_AS        (TM_HINT_SIZE / 2)               /* 150 */
#define TM_HINT_APIX      (TM_HINT_AS * TM_HINT_AS)
#define TM_HINT_ALIGN_RANGE 15
/* Document units → query pixels (design §4.1: 600 → 300). */
#define TM_HINT_DOC_SCALE ((float)TM_HINT_SIZE / TM_DOC_SIZE)

/* The most units any single work item costs; a budget at least this large
 * is never exceeded by a slice. */
#define TM_HINT_ITEM_MAX_UNITS 3000

/* ---- variants ------------------------------------------------------------- */
enum {
    /* The paper's method throughout: no stop-list (every posting list is
     * visited, however long), votes weighted by the plain count of matching
     * sketches (uncapped), the top by votes (no rescoring), no prior in the
     * agreement map. */
    TM_HINT_FLAG_PAPER = 1u << 0,
    /* Alignment off: every image at its voting translation (eval only). */
    TM_HINT_FLAG_NO_ALIGN = 1u << 1,
    /* The hashed pair counter whatever the database size (tests). */
    TM_HINT_FLAG_PAIR_HASH = 1u << 2,
    /* No rescoring: the top are the best by index votes (eval). */
    TM_HINT_FLAG_NO_RESCORE = 1u << 3,
};

typedef struct {
    unsigned flags;
    uint32_t list_cap;        /* stop-list length (ignored with FLAG_PAPER)   */
    uint32_t match_cap;       /* vote weight cap (ignored with FLAG_PAPER)    */
    uint32_t match_min;       /* fewer shared sketches cast no vote (ignored
                                 with FLAG_PAPER)                             */
    uint32_t vote_capacity;   /* ≤ TM_HINT_VOTE_CAP, a power of two (tests)   */
} tm_hint_params_t;

typedef enum {
    TM_HINT_OK = 0,
    TM_HINT_VOTES_FULL,       /* the vote table filled: the hint is partial   */
    TM_HINT_NO_DB,            /* no database, or one with too many images     */
} tm_hint_status_t;

/* One of the top matches.  Translation convention: a database pixel p shows
 * the query pixel p − (tx, ty); after alignment, p − (ax, ay). */
typedef struct {
    uint32_t image;           /* database image id                            */
    int32_t score;            /* votes in its best translation bin            */
    int tx, ty;               /* voting translation, query pixels             */
    int ax, ay;               /* aligned translation, query pixels            */
    float align_score;        /* orientation-weighted correlation, 0..1       */
    float weight;             /* global weight in the blend                   */
} tm_hint_match_t;

/* Work-queue phases (in order). */
typedef enum {
    TM_HINT_PH_IDLE = 0, TM_HINT_PH_EDGES, TM_HINT_PH_FOLD, TM_HINT_PH_DESCRIBE, TM_HINT_PH_VOTE,
    TM_HINT_PH_RANK, TM_HINT_PH_RESCORE, TM_HINT_PH_ALIGN_PREP, TM_HINT_PH_ALIGN, TM_HINT_PH_BLEND,
    TM_HINT_PH_DONE
} tm_hint_phase_t;

typedef struct {
    uint32_t key;
    int32_t val;
} tm_hint_vslot_t;

/* An entry of the ranking heap (static_hint.c): best score of an image,
 * the vote key of that bin, and the image's slot in the position map. */
typedef struct {
    int32_t score;
    uint32_t key;
    uint16_t mslot;
} tm_hint_rk_t;
#define TM_HINT_RMAP_BITS 10   /* position map: 1,024 slots ≥ 4 × candidates */
_Static_assert(4 * TM_HINT_CANDIDATES <= (1 << TM_HINT_RMAP_BITS), "the position map stays sparse");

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
} tm_hint_stats_t;

typedef struct {
    /* set-up */
    const tm_db_t *db;
    tm_hint_params_t params;
    uint32_t image_count;
    uint32_t list_cap;        /* stop-list in use: params.list_cap            */
    tm_minhash_t mh;
    tm_bice_work_t bwork;
    tm_edgemap_work_t ework;
    const uint32_t *fwd;      /* the database's patch sketches (hintdb.h)     */
    int rescore;              /* candidates are rescored from fwd             */
    int n_keep;               /* ranking keeps: TM_HINT_CANDIDATES or _TOP    */
    uint32_t qrows[TM_HINT_QGRID];  /* valid query patches, a bit each (rescoring) */

    /* the query */
    uint8_t grey[TM_HINT_PIXELS];
    tm_edgemap_t em;
    uint32_t qsk[TM_HINT_QPATCHES][TM_MINHASH_N];   /* current sketches     */
    uint32_t vsk[TM_HINT_QPATCHES][TM_MINHASH_N];   /* sketches that voted  */
    uint8_t qvalid[TM_HINT_QPATCHES], vvalid[TM_HINT_QPATCHES];
    /* postings the sketches of qsk / vsk visit, and the list_cap that
     * count was taken at (UINT32_MAX: not taken); item costs only */
    uint32_t qpost[TM_HINT_QPATCHES], qpost_cap[TM_HINT_QPATCHES];
    uint32_t vpost[TM_HINT_QPATCHES], vpost_cap[TM_HINT_QPATCHES];
    /* … and the lists themselves (NULL, 0: no sketch, or stopped), with
     * how many were stopped; valid under the same tag */
    const uint32_t *qlp[TM_HINT_QPATCHES][TM_MINHASH_N], *vlp[TM_HINT_QPATCHES][TM_MINHASH_N];
    uint32_t qll[TM_HINT_QPATCHES][TM_MINHASH_N], vll[TM_HINT_QPATCHES][TM_MINHASH_N];
    uint16_t qstop[TM_HINT_QPATCHES];
    uint8_t qdirty[TM_HINT_QPATCHES];
    /* per query patch, the coarse BICE histogram of the edge map as it was
     * last folded in (hmag, hori), and its count of edge pixels: after a
     * stroke only the pixels that changed are taken out and put back in
     * (bice.h), over srect, the pixels that may differ */
    tm_bice_hist_t qhist[TM_HINT_QPATCHES];
    uint16_t qcount[TM_HINT_QPATCHES];
    uint8_t hmag[TM_HINT_PIXELS], hori[TM_HINT_PIXELS];
    tm_edgemap_rect_t srect;
    uint32_t item_units;       /* units the last item really spent          */

    /* votes: key = image · 33² + bin + 1 (0 = empty), and the value beside
     * it, so a probe reads one cache line */
    tm_hint_vslot_t vslot[TM_HINT_VOTE_CAP];
    uint32_t vused[TM_HINT_VOTE_CAP];               /* occupied slots       */
    uint32_t n_vused, vmask, vshift, vlimit;
    int vdense;                /* a slot per (image, bin): slot = key − 1   */
    int votes_full, rebuild;
    uint32_t rebuild_at;       /* occupied slots that start a rebuild       */
    /* incremental ranking: slots with ≥ hot_thr votes (static_hint.c) */
    uint8_t vhot[TM_HINT_VOTE_CAP];
    uint32_t hot[TM_HINT_HOT_CAP];
    uint32_t n_hot;
    int32_t hot_thr;
    int hot_valid, hot_over;

    /* per-patch pair counting (how many of the 20 sketches matched):
     * direct, or hashed for large databases (static_hint.c) */
    int pair_direct;
    int8_t delta_w[1u << 15];  /* vote change of a packed old/new count      */
    uint32_t pair_limit;       /* postings one counting pass may visit      */
    uint16_t pdirect[TM_HINT_DIRECT_IMAGES * TM_DB_PATCHES_PER_IMAGE];
    uint32_t pkey[TM_HINT_PAIR_CAP];
    uint16_t pcount[TM_HINT_PAIR_CAP], pstamp[TM_HINT_PAIR_CAP];
    uint16_t stamp;
    uint32_t plist[TM_HINT_PAIR_LIST > TM_HINT_PAIR_CAP ? TM_HINT_PAIR_LIST : TM_HINT_PAIR_CAP];
    /* the votes of one counting pass, cast in a batch (static_hint.c) */
    uint32_t bslot[TM_HINT_PAIR_LIST > TM_HINT_PAIR_CAP ? TM_HINT_PAIR_LIST : TM_HINT_PAIR_CAP];
    int8_t vweight[TM_HINT_PAIR_LIST > TM_HINT_PAIR_CAP ? TM_HINT_PAIR_LIST : TM_HINT_PAIR_CAP];

    /* work queue */
    tm_hint_phase_t phase;
    int busy;
    tm_edgemap_rect_t dirty;   /* grey pixels changed since the last hint   */
    tm_edgemap_rect_t erect;   /* edge-map pixels to recompute              */
    int cursor, sub;           /* position inside the phase                 */

    /* ranking */
    tm_hint_match_t top[TM_HINT_TOP];
    int n_top;
    tm_hint_match_t rank[TM_HINT_CANDIDATES];      /* best by votes        */
    int n_rank;
    tm_hint_rk_t rheap[TM_HINT_CANDIDATES];        /* while ranking        */
    int n_heap;
    int32_t rank_best;                             /* best offered         */
    uint32_t rmap_img[1 << TM_HINT_RMAP_BITS];     /* image + 1, 0 = free  */
    uint16_t rmap_pos[1 << TM_HINT_RMAP_BITS];     /* its heap position    */
    tm_hint_match_t shown[TM_HINT_TOP];             /* top, by final weight */

    /* alignment and blending, at TM_HINT_AS */
    uint8_t sk150[TM_HINT_APIX];                    /* sketch edge strength */
    uint8_t ptx[TM_HINT_ALIGN_POINTS], pty[TM_HINT_ALIGN_POINTS];
    uint8_t pto[TM_HINT_ALIGN_POINTS];              /* coarse orientation   */
    uint16_t ptw[TM_HINT_ALIGN_POINTS];
    int n_pts;
    uint32_t pts_weight;
    uint16_t skpix[TM_HINT_APIX];                   /* sketch pixels        */
    int n_skpix;
    uint8_t d150[TM_HINT_APIX];                     /* scratch              */
    uint16_t plane[4][TM_HINT_APIX];                /* oriented edges       */
    uint8_t aligned[TM_HINT_TOP][TM_HINT_APIX];     /* decoded, unshifted   */
    uint32_t dec_img[TM_HINT_TOP];                  /* … which image        */
    uint8_t dec_ok[TM_HINT_TOP];
    uint16_t up[TM_HINT_AS * TM_HINT_SIZE];         /* upsampling pass      */
    int32_t integ[2][(TM_HINT_AS + 1) * (TM_HINT_AS + 1)];
    float acc[TM_HINT_APIX], blur[TM_HINT_APIX], tmp[TM_HINT_APIX];
    uint8_t hint[TM_HINT_PIXELS];                   /* the shadow, 0..255   */
    int has_hint;
    float pose[TM_DB_POSE_JOINTS][2];               /* document units       */
    int has_pose;

    tm_hint_status_t status;
    tm_hint_stats_t stats;
    uint32_t slice_units;      /* units spent in the current slice          */
} tm_static_hint_t;

/* ---- life ----------------------------------------------------------------- */
void tm_hint_params_default(tm_hint_params_t *p);
/* Sets up the engine for db (which must stay open).  params NULL = default.
 * Returns TM_HINT_OK or TM_HINT_NO_DB (db NULL or > TM_HINT_MAX_IMAGES
 * images: the engine then stays idle and gives no hint). */
tm_hint_status_t tm_hint_init(tm_static_hint_t *h, const tm_db_t *db,
                              const tm_hint_params_t *params);
/* Forgets the query (a blank canvas, no votes, no hint). */
void tm_hint_reset(tm_static_hint_t *h);

/* ---- updates -------------------------------------------------------------- */
/* The query image changed inside `dirty` (query pixels; grey is the whole
 * current 300×300 query image, 255 = paper, and is copied).  Schedules the
 * update; an update already running is merged.  Cheap: no work is done. */
void tm_hint_begin_update(tm_static_hint_t *h, const uint8_t *grey,
                          tm_edgemap_rect_t dirty);
/* Runs queued work items until `budget_units` would be exceeded (at least
 * one item runs).  Returns 1 when the hint is complete, 0 when work is left. */
int tm_hint_step(tm_static_hint_t *h, uint32_t budget_units);
/* Runs everything queued (tests, the CLI). */
void tm_hint_finish(tm_static_hint_t *h);
static inline int tm_hint_busy(const tm_static_hint_t *h) { return h->busy; }

/* ---- results (valid when not busy) ---------------------------------------- */
/* The shadow, 300×300, 0 = nothing .. 255 = strongest; NULL when there is no
 * hint (blank canvas or no match). */
const uint8_t *tm_hint_image(const tm_static_hint_t *h);
int tm_hint_top(const tm_static_hint_t *h, const tm_hint_match_t **out);
/* Blended 2D pose of the top matches whose pose is known, in document units
 * (joints of skeleton.h); returns 0 when none is known. */
int tm_hint_pose(const tm_static_hint_t *h, float joints[TM_DB_POSE_JOINTS][2]);
static inline tm_hint_status_t tm_hint_status(const tm_static_hint_t *h) { return h->status; }
static inline const tm_hint_stats_t *tm_hint_stats(const tm_static_hint_t *h) { return &h->stats; }

/* Votes for image in translation bin (bx, by) (tests, eval); bins are
 * (t + 240) / 15 for t = database − query position. */
int32_t tm_hint_vote(const tm_static_hint_t *h, uint32_t image, int bx, int by);
/* The exact vote of image in bin (bx, by), from the database's patch
 * sketches: what the bin would hold without a stop-list (rescoring; 0
 * without patch sketches). */
int32_t tm_hint_rescore_bin(const tm_static_hint_t *h, uint32_t image, int bx, int by);
/* 1 when both engines hold exactly the same non-zero votes. */
int tm_hint_votes_equal(const tm_static_hint_t *a, const tm_static_hint_t *b);
/* Visits every non-zero vote (tests). */
void tm_hint_votes_each(const tm_static_hint_t *h,
                        void (*fn)(void *ctx, uint32_t image, int bx, int by, int32_t v),
                        void *ctx);

/* ---- the query image ------------------------------------------------------ */
/* Renders the strokes of frame into out (300×300, 255 = paper, 0 = ink),
 * document units scaled by TM_HINT_DOC_SCALE. */
void tm_hint_render_query(const tm_doc_t *doc, const tm_frame_t *frame,
                          uint8_t out[TM_HINT_PIXELS]);
/* The same, only inside rect (query pixels); pixels outside are kept. */
void tm_hint_render_query_rect(const tm_doc_t *doc, const tm_frame_t *frame,
                               tm_edgemap_rect_t rect, uint8_t out[TM_HINT_PIXELS]);
/* Query-pixel rectangle of a document box (x0, y0, x1, y1), padded by 2 px
 * for anti-aliasing; clipped to the image. */
tm_edgemap_rect_t tm_hint_rect_from_doc(const float bbox[4]);

#endif
