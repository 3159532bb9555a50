/* draw_helpers.h — synthetic grey images for the descriptor tests and
 * benches: TM_EDGE_SIZE × TM_EDGE_SIZE, 8-bit, row-major (the edge map's
 * input convention, shadow/edgemap.h).  Lines are hard-edged discs swept
 * along a segment; steps are anti-aliased over one pixel like a real edge
 * image.  No allocation; depends on shadow/edgemap.h for the size. */
#ifndef TM_DRAW_HELPERS_H
#define TM_DRAW_HELPERS_H

#include <stdint.h>

#include "shadow/edgemap.h"

/* Dark (0) line segment of width w from (x0, y0) to (x1, y1) on img: every
 * pixel whose centre lies within w/2 of the segment. */
void image_line(uint8_t *img, float x0, float y0, float x1, float y1, float w);

/* Half-plane step over the whole of img: black where
 * (x − cx)·nx + (y − cy)·ny < 0, white beyond, grey over the one pixel
 * between (a hard staircase at a shallow angle would add stair-step
 * orientations of its own). */
void image_step(uint8_t *img, float cx, float cy, float nx, float ny);

#endif
