/* bezier.h — error-bounded fitting of cubic Bézier chains to pen samples.
 *
 * The paper turns every stroke into cubic Béziers before rigging; we keep
 * the raw samples too and deform both.  The fit is Schneider's method
 * (Graphics Gems, 1990): chord-length parameters, a least-squares cubic
 * with fixed end tangents, Newton re-parameterisation, and a split at the
 * worst sample when the error stays above the tolerance.  The bound holds
 * on every sample: a two-sample piece is fitted exactly by a line.
 *
 * No allocation: the caller hands in the output array and a scratch array
 * of n floats. */
#ifndef TM_BEZIER_H
#define TM_BEZIER_H

#include <stdint.h>
#include "doc.h"

/* Fits n samples; writes 3·segments + 1 control points to out.  Returns the
 * number of points written, or -1 when max_out is too small. */
int tm_bezier_fit(const tm_sample_t *pts, uint32_t n, float tol,
                  tm_vec2_t *out, uint32_t max_out, float *scratch_u);

/* Point of one cubic segment (4 control points) at t in [0, 1]. */
tm_vec2_t tm_bezier_eval(const tm_vec2_t *c, float t);

/* Largest distance from any sample to the chain (dense search; tests). */
float tm_bezier_max_distance(const tm_sample_t *pts, uint32_t n,
                             const tm_vec2_t *chain, uint32_t n_chain);

#endif
