/* edgemap.h — edge strength and orientation of a 300×300 grey image, the
 * input of the BICE descriptor (design §4.1, Zitnick ECCV 2010 §3).
 *
 * Both the database images (db-builder) and the query image (the canvas
 * strokes rendered to 300×300 by the hint engine) go through this same code,
 * so the descriptor that built the index is the one that queries it.
 *
 * Input convention: 8-bit grey, row-major, TM_EDGE_SIZE × TM_EDGE_SIZE, any
 * polarity (the authors' images are dark edges on white; ink on paper is the
 * same).  Only the gradient is used, and orientation is taken modulo π, so a
 * dark line on white and a white line on black give the same map.
 *
 * Steps (design §4.1): Gaussian blur σ 0.5; central-difference gradient;
 * magnitude divided by its local average (Gaussian σ 3), the average floored
 * at ε = 4 grey levels; normalised strengths below 0.02 are no edge.
 *
 * Limits: fixed size (TM_EDGE_SIZE); no heap allocation — every buffer is in
 * the caller's tm_edgemap_work_t, which the app allocates once at start-up.
 * Depends on: tm_rect.h (tm_box_t), libm (expf, sqrtf only at table
 * set-up / per pixel). */
#ifndef TM_EDGEMAP_H
#define TM_EDGEMAP_H

#include <stdint.h>

#include "tm_rect.h"

#define TM_EDGE_SIZE      300
#define TM_EDGE_PIXELS    (TM_EDGE_SIZE * TM_EDGE_SIZE)

/* Orientation levels over [0, π): the gradient (edge normal) direction
 * quantised, level q centred on q·π/64 (0 = vertical edge, 32 = horizontal);
 * 2.8° steps, finer than the descriptor's 8 fine orientation bins need. */
#define TM_EDGE_ORI_LEVELS 64

/* Strength is stored as uint8 = round(strength × TM_EDGE_MAG_SCALE), clamped
 * to 255 (strength ≈ 4 saturates; edges of thin lines peak near 2). */
#define TM_EDGE_MAG_SCALE 64.0f

/* Parameters of design §4.1 (kept as named constants so a change stays
 * measurable against the old value). */
#define TM_EDGE_BLUR_SIGMA   0.5f
#define TM_EDGE_AVG_SIGMA    3.0f
#define TM_EDGE_AVG_RADIUS   9        /* 3σ */
#define TM_EDGE_AVG_FLOOR    4.0f     /* ε, grey levels */
#define TM_EDGE_MIN_STRENGTH 0.02f

/* The result: mag == 0 means "not an edge pixel"; ori is meaningful only
 * where mag > 0. */
typedef struct {
    uint8_t mag[TM_EDGE_PIXELS];
    uint8_t ori[TM_EDGE_PIXELS];
} tm_edgemap_t;

/* Caller-provided scratch (≈ 1.1 MB); keep one per thread. */
typedef struct {
    float blur[TM_EDGE_PIXELS];   /* σ 0.5 blurred grey                 */
    float grad[TM_EDGE_PIXELS];   /* gradient magnitude                 */
    float tmp[TM_EDGE_PIXELS];    /* horizontal pass of the σ 3 average */
    float row[TM_EDGE_SIZE];      /* one row of the vertical pass       */
    float kernel[2 * TM_EDGE_AVG_RADIUS + 1];
    float blur_k0, blur_k1;       /* σ 0.5 taps: centre, neighbours     */
    int pre[TM_EDGE_SIZE + 1];    /* non-zero gradients, prefix count    */
    int16_t flatv[TM_EDGE_SIZE];  /* flat grey row: its value, else −1  */
    uint8_t gnz[TM_EDGE_SIZE];    /* gradient row may be non-zero       */
    uint8_t bneed[TM_EDGE_SIZE];  /* blur row read by such a row        */
    int ready;
} tm_edgemap_work_t;


/* Fills the kernels; call once before the first compute. */
void tm_edgemap_work_init(tm_edgemap_work_t *work);

/* Edge map of the whole image. */
void tm_edgemap_compute(tm_edgemap_t *out, const uint8_t *grey,
                        tm_edgemap_work_t *work);

/* Recomputes only the output pixels inside `rect` (clipped to the image);
 * pixels outside keep their values.  The result inside `rect` is exactly
 * what tm_edgemap_compute gives, so the query can update the map after a
 * stroke without redoing all of it (design §4.1, "incremental"). */
void tm_edgemap_compute_rect(tm_edgemap_t *out, const uint8_t *grey,
                             tm_edgemap_work_t *work, tm_box_t rect);

/* Number of edge pixels (mag > 0) inside `rect` (clipped). */
int tm_edgemap_count_rect(const tm_edgemap_t *em, tm_box_t rect);

#endif
