/* render.h — the software renderer: XRGB8888 images, anti-aliased
 * variable-width strokes, fills.
 *
 * A stroke is the union of tapered capsules, one per pair of samples, with
 * the radius following the pressure.  Each capsule writes its coverage into
 * an 8-bit mask with max(), so joints do not darken; the mask is then blended
 * once with the ink colour.  Everything is clipped to a rectangle, so the
 * same code redraws a whole screen or one dirty rectangle, pixel for pixel
 * alike.  A capsule visits only the pixels whose centre lies within its
 * largest radius and a half pixel of its segment's box (and, when wide,
 * each row's cut through it), four at a time with Advanced SIMD, skipping
 * four already fully covered.  No allocation: the caller owns every
 * buffer. */
#ifndef TM_RENDER_H
#define TM_RENDER_H

#include <stdint.h>
#include "doc/doc.h"
#include "tm_rect.h"

typedef struct {
    uint32_t *px;
    int w, h, stride;            /* stride in pixels */
} tm_image_t;

/* Document units → image pixels: px = ox + x · scale. */
typedef struct { float scale, ox, oy; } tm_xform_t;

static inline uint32_t tm_rgb(unsigned r, unsigned g, unsigned b)
{ return (r << 16) | (g << 8) | b; }

void tm_render_fill(tm_image_t *img, tm_rect_t r, uint32_t color);
/* Rounded rectangle with anti-aliased corners, clipped. */
void tm_render_round_rect(tm_image_t *img, tm_rect_t r, int radius, uint32_t color,
                          tm_rect_t clip);
void tm_render_frame_rect(tm_image_t *img, tm_rect_t r, int thickness, uint32_t color,
                          tm_rect_t clip);
/* Blends color over the image with 8-bit coverage alpha (0..255):
 * (x·a + y·(255 − a)) / 255 with exact rounding, per channel. */
static inline uint32_t tm_render_blend(uint32_t dst, uint32_t src, unsigned a)
{
    unsigned ia = 255 - a;
    unsigned rb = ((src & 0xff00ffu) * a + (dst & 0xff00ffu) * ia) + 0x800080u;
    unsigned g = ((src & 0x00ff00u) * a + (dst & 0x00ff00u) * ia) + 0x008000u;
    rb = ((rb + ((rb >> 8) & 0xff00ffu)) >> 8) & 0xff00ffu;
    g = ((g + ((g >> 8) & 0x00ff00u)) >> 8) & 0x00ff00u;
    return rb | g;
}

/* Pixel bounds of document box bb under xf, grown by pad pixels. */
tm_rect_t tm_render_doc_rect(const float *bb, tm_xform_t xf, int pad);

/* Rasterises samples [0, n) as one stroke into mask (same size and stride
 * as the image it will be blended into), clipped; returns the touched
 * rectangle.  Widths in doc units (tm_doc_ink_width of each pressure). */
tm_rect_t tm_render_stroke_mask(uint8_t *mask, int stride, const tm_sample_t *s, uint32_t n,
                                float width, tm_xform_t xf, tm_rect_t clip);
/* A grid of tiles (1 << shift pixels square, w × h of them, row-major;
 * nonzero: on) that limits which capsules a stroke draws. */
typedef struct { const uint8_t *on; int shift, w, h; } tm_tiles_t;
/* tm_render_stroke_mask drawing only the capsules whose box meets a tile
 * that is on: pixels in those tiles get exactly what the whole stroke
 * gives them; others may get part of it. */
tm_rect_t tm_render_stroke_mask_tiles(uint8_t *mask, int stride, const tm_sample_t *s, uint32_t n,
                                      float width, tm_xform_t xf, tm_rect_t clip, const tm_tiles_t *tiles);
/* Blends mask · alpha/255 of color into img over r and clears the mask there. */
void tm_render_mask_blend(tm_image_t *img, uint8_t *mask, tm_rect_t r, uint32_t color,
                          unsigned alpha);
/* The two together. */
void tm_render_stroke(tm_image_t *img, uint8_t *mask, const tm_sample_t *s, uint32_t n,
                      float width, tm_xform_t xf, tm_rect_t clip, uint32_t color,
                      unsigned alpha);

/* Draws every stroke of a frame whose box meets clip. */
void tm_render_frame_strokes(tm_image_t *img, uint8_t *mask, const tm_doc_t *doc,
                             const tm_frame_t *f, tm_xform_t xf, tm_rect_t clip,
                             uint32_t color, unsigned alpha);

#endif
