/* static_hint_state.h — the static hint engine's state, tm_static_hint_t.
 *
 * Included by static_hint.h (callers allocate the state by value, so they
 * need its size); only the engine's .c files read the fields, callers go
 * through the functions of static_hint.h.  ≈ 29 MB with the defaults of
 * tm_config.h: 10.6 MB the direct pair counter (a database touches 162
 * bytes of it per figure), 8 MB the vote table.
 *
 * Depends on tm_config.h, bice.h, edgemap.h, hintdb.h, minhash.h (through
 * static_hint.h). */
#ifndef TM_STATIC_HINT_STATE_H
#define TM_STATIC_HINT_STATE_H

#ifndef TM_STATIC_HINT_H
#error "include shadow/static_hint.h, not this header"
#endif

#define TM_STATIC_HINT_QGRID     TM_BICE_QUERY_GRID               /* 17  */
#define TM_STATIC_HINT_QPATCHES  (TM_STATIC_HINT_QGRID * TM_STATIC_HINT_QGRID)  /* 289 */
#define TM_STATIC_HINT_VOTE_CAP  (1u << TM_STATIC_HINT_VOTE_BITS)
#define TM_STATIC_HINT_PAIR_CAP  (1u << TM_STATIC_HINT_PAIR_BITS)
/* Entries of the pair list and of a vote batch: the larger of the direct
 * counter's posting limit and the hashed counter's slots. */
#define TM_STATIC_HINT_PAIR_LIST_CAP (TM_STATIC_HINT_PAIR_LIST > TM_STATIC_HINT_PAIR_CAP ? TM_STATIC_HINT_PAIR_LIST : TM_STATIC_HINT_PAIR_CAP)
/* Alignment works at half resolution (the authors used 160×160; 150 is
 * exactly half of 300, so no resampling error), searching ±15 px there in x
 * then in y, as the authors do. */
#define TM_STATIC_HINT_AS        (TM_STATIC_HINT_SIZE / 2)               /* 150 */
#define TM_STATIC_HINT_APIX      (TM_STATIC_HINT_AS * TM_STATIC_HINT_AS)
#define TM_STATIC_HINT_ALIGN_RANGE 15

/* Work-queue phases (in order). */
typedef enum {
    TM_STATIC_HINT_PH_IDLE = 0, TM_STATIC_HINT_PH_EDGES, TM_STATIC_HINT_PH_FOLD, TM_STATIC_HINT_PH_DESCRIBE, TM_STATIC_HINT_PH_VOTE,
    TM_STATIC_HINT_PH_RANK, TM_STATIC_HINT_PH_RESCORE, TM_STATIC_HINT_PH_ALIGN_PREP, TM_STATIC_HINT_PH_ALIGN, TM_STATIC_HINT_PH_BLEND,
    TM_STATIC_HINT_PH_DONE
} tm_static_hint_phase_t;

/* A vote slot: key = image · 33² + bin + 1 (0 = empty), and the votes
 * beside it, so a probe reads one cache line. */
typedef struct {
    uint32_t key;
    int32_t val;
} tm_static_hint_vslot_t;

/* An entry of the ranking heap (hint_rank.c): best score of an image, the
 * vote key of that bin, and the image's slot in the position map. */
typedef struct {
    int32_t score;
    uint32_t key;
    uint16_t map_slot;
} tm_static_hint_rk_t;
#define TM_STATIC_HINT_RMAP_BITS 10   /* position map: 1,024 slots ≥ 4 × candidates */
_Static_assert(4 * TM_STATIC_HINT_CANDIDATES <= (1 << TM_STATIC_HINT_RMAP_BITS), "the position map stays sparse");

typedef struct {
    /* ---- set-up (tm_static_hint_init) */
    const tm_db_t *db;                  /* the open database (NULL: idle)      */
    tm_static_hint_params_t params;            /* variant and knobs in use            */
    uint32_t image_count;               /* figures in db                       */
    uint32_t list_cap;                  /* stop-list in use: params.list_cap   */
    tm_minhash_t minhash;               /* the builder's min-hash functions    */
    tm_bice_work_t bice_work;           /* BICE tables                         */
    tm_edgemap_work_t edge_work;        /* edge-map scratch                    */
    const uint16_t *patch_sketches;     /* the database's patch sketches
                                           (hintdb.h), NULL without them      */
    int rescore;                        /* candidates are rescored from them   */
    int n_keep;                         /* ranking keeps: _CANDIDATES or _TOP  */
    uint32_t valid_rows[TM_STATIC_HINT_QGRID]; /* per row, a bit per valid query
                                           patch (rescoring)                   */
    /* per valid query patch, its sketches as key indices of the tables
     * (TM_DB_NO_KEY: not there), as the patch sketches hold them */
    uint16_t sketch_key[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];

    /* ---- the query (hint_query.c): image, edges, histograms, sketches */
    uint8_t grey[TM_STATIC_HINT_PIXELS];       /* query image, 255 = paper            */
    tm_edgemap_t edge_map;              /* its edge map                        */
    uint32_t sketch[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];       /* current sketches  */
    uint32_t voted_sketch[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N]; /* those that voted  */
    uint8_t sketch_valid[TM_STATIC_HINT_QPATCHES];  /* the patch has a sketch         */
    uint8_t voted_valid[TM_STATIC_HINT_QPATCHES];   /* … its votes are in the table   */
    /* postings the current / voted sketches visit, and the stop-list tag
     * that count was taken at (UINT32_MAX: not taken); item costs only */
    uint32_t postings[TM_STATIC_HINT_QPATCHES];           /* current sketches        */
    uint32_t postings_tag[TM_STATIC_HINT_QPATCHES];       /* … counted at this tag   */
    uint32_t voted_postings[TM_STATIC_HINT_QPATCHES];     /* voted sketches          */
    uint32_t voted_postings_tag[TM_STATIC_HINT_QPATCHES]; /* … counted at this tag   */
    /* the posting lists themselves (NULL, 0: no sketch, or stopped), valid
     * under the same tags */
    const uint8_t *lists[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];         /* current */
    const uint8_t *voted_lists[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];   /* voted   */
    uint32_t list_len[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];            /* current */
    uint32_t voted_list_len[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];      /* voted   */
    uint16_t stopped_lists[TM_STATIC_HINT_QPATCHES];  /* current lists stop-listed   */
    uint8_t patch_dirty[TM_STATIC_HINT_QPATCHES];     /* histogram changed           */
    /* per query patch, the coarse BICE histogram of the edge map as last
     * folded in, and its count of edge pixels (the blank test) */
    tm_bice_hist_t patch_hist[TM_STATIC_HINT_QPATCHES];
    uint16_t patch_edges[TM_STATIC_HINT_QPATCHES];
    uint8_t folded_mag[TM_STATIC_HINT_PIXELS];        /* edge map the histograms hold */
    uint8_t folded_ori[TM_STATIC_HINT_PIXELS];        /* … its orientations          */
    tm_box_t fold_rect;               /* pixels that may differ      */
    uint32_t item_units;                       /* units the last item spent   */

    /* ---- votes (hint_votes.c) */
    tm_static_hint_vslot_t vote_slot[TM_STATIC_HINT_VOTE_CAP];   /* the vote table           */
    uint32_t vote_used[TM_STATIC_HINT_VOTE_CAP];          /* occupied slots, listed   */
    uint32_t n_vote_used;                          /* … how many               */
    uint32_t vote_mask;                            /* capacity − 1             */
    uint32_t vote_shift;                           /* 32 − log2 capacity       */
    uint32_t vote_fill_limit;                      /* 7/8 of the capacity      */
    int vote_dense;                 /* a slot per (image, bin): slot = key − 1 */
    int votes_full;                 /* a vote was dropped                      */
    int rebuild;                    /* rebuild the table in this update        */
    uint32_t rebuild_at;            /* occupied slots that start a rebuild     */
    /* incremental ranking: the slots with ≥ hot_threshold votes */
    uint8_t slot_hot[TM_STATIC_HINT_VOTE_CAP];            /* slot is on the list      */
    uint32_t hot_slots[TM_STATIC_HINT_HOT_CAP];           /* the hot list             */
    uint32_t n_hot;                                /* … its length             */
    int32_t hot_threshold;                         /* votes that list a slot   */
    int hot_valid;                                 /* the list is complete     */
    int hot_over;                                  /* it overflowed (a scan)   */

    /* ---- pair counting (hint_votes.c): per database patch, how many of
     * the 20 sketches of one query patch it shares */
    int pair_direct;                    /* direct counters, else hashed        */
    int8_t delta_weight[1u << 15];      /* vote change of a packed old/new count */
    uint32_t pair_limit;                /* postings one counting pass may visit */
    uint16_t pair_counts[TM_STATIC_HINT_DIRECT_IMAGES * TM_DB_PATCHES_PER_IMAGE]; /* direct */
    uint32_t pair_key[TM_STATIC_HINT_PAIR_CAP];      /* hashed: database patch        */
    uint16_t pair_count[TM_STATIC_HINT_PAIR_CAP];    /* hashed: its count             */
    uint16_t pair_stamp[TM_STATIC_HINT_PAIR_CAP];    /* hashed: pass that wrote it    */
    uint16_t pair_stamp_now;                  /* the current pass              */
    uint32_t pair_list[TM_STATIC_HINT_PAIR_LIST_CAP];   /* patches (slots) counted    */
    /* the votes of one counting pass, cast in a batch */
    uint32_t batch_slot[TM_STATIC_HINT_PAIR_LIST_CAP];  /* home slot of each vote     */
    int8_t batch_weight[TM_STATIC_HINT_PAIR_LIST_CAP];  /* its weight                 */

    /* ---- work queue (static_hint.c) */
    tm_static_hint_phase_t phase;              /* phase of the next item              */
    int busy;                           /* an update is running                */
    tm_box_t dirty;            /* grey pixels changed since the last hint */
    tm_box_t edge_rect;        /* edge-map pixels to recompute        */
    int cursor, sub;                    /* position inside the phase           */

    /* ---- ranking (hint_rank.c) */
    tm_static_hint_match_t top[TM_STATIC_HINT_TOP];            /* the top, by score        */
    int n_top;                                   /* … how many               */
    tm_static_hint_match_t rank[TM_STATIC_HINT_CANDIDATES];    /* best by votes            */
    int n_rank;                                  /* … how many               */
    tm_static_hint_rk_t rank_heap[TM_STATIC_HINT_CANDIDATES];  /* while ranking            */
    int n_rank_heap;                             /* … its size               */
    int32_t rank_best;                           /* best score offered       */
    uint32_t rank_map_image[1 << TM_STATIC_HINT_RMAP_BITS]; /* image + 1, 0 = free  */
    uint16_t rank_map_pos[1 << TM_STATIC_HINT_RMAP_BITS];   /* its heap position    */
    tm_static_hint_match_t shown[TM_STATIC_HINT_TOP];          /* top, by final weight     */

    /* ---- alignment and blending (hint_blend.c), at TM_STATIC_HINT_AS */
    uint8_t sketch_half[TM_STATIC_HINT_APIX];           /* sketch edge strength     */
    uint8_t point_x[TM_STATIC_HINT_ALIGN_POINTS];       /* alignment points         */
    uint8_t point_y[TM_STATIC_HINT_ALIGN_POINTS];
    uint8_t point_ori[TM_STATIC_HINT_ALIGN_POINTS];     /* coarse orientation, 0..3 */
    uint16_t point_weight[TM_STATIC_HINT_ALIGN_POINTS]; /* edge strength            */
    int n_points;                                /* points in use            */
    uint32_t points_weight;                      /* sum of their weights     */
    uint16_t sketch_pixels[TM_STATIC_HINT_APIX];        /* indices of sketch pixels */
    int n_sketch_pixels;                         /* … how many               */
    uint8_t half_scratch[TM_STATIC_HINT_APIX];          /* scratch                  */
    uint16_t planes[4][TM_STATIC_HINT_APIX];            /* oriented edges of an image */
    uint8_t aligned[TM_STATIC_HINT_TOP][TM_STATIC_HINT_APIX];  /* decoded, unshifted       */
    uint32_t decoded_image[TM_STATIC_HINT_TOP];         /* … which image            */
    uint8_t decoded_ok[TM_STATIC_HINT_TOP];             /* … slot holds one         */
    uint16_t upsample[TM_STATIC_HINT_AS * TM_STATIC_HINT_SIZE];   /* upsampling pass       */
    int32_t integral[2][(TM_STATIC_HINT_AS + 1) * (TM_STATIC_HINT_AS + 1)]; /* agreement
                                                    numerator, denominator */
    float blend_sum[TM_STATIC_HINT_APIX];               /* weighted sum of images   */
    float blend_blur[TM_STATIC_HINT_APIX];              /* its blurred copy         */
    float blend_tmp[TM_STATIC_HINT_APIX];               /* blur pass, product       */
    uint8_t hint[TM_STATIC_HINT_PIXELS];                /* the shadow, 0..255       */
    int has_hint;                                /* hint holds one           */
    float pose[TM_DB_POSE_JOINTS][2];            /* blended pose, document units */
    int has_pose;                                /* pose holds one           */

    tm_static_hint_status_t status;            /* last status                         */
    tm_static_hint_stats_t stats;              /* counters (tests, bench)             */
    uint32_t slice_units;               /* units spent in the current slice    */
} tm_static_hint_t;

#endif
