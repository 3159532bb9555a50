/* tm_math.h — small integer helpers shared by the core's modules.
 * Header only, no dependencies. */
#ifndef TM_MATH_H
#define TM_MATH_H

/* v limited to [lo, hi] (lo ≤ hi). */
static inline int tm_clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

#endif
