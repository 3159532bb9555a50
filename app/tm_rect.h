/* tm_rect.h — the core's integer rectangles, in two forms:
 *   tm_rect_t  origin and size, framebuffer pixels (layout, dirty regions);
 *   tm_box_t   half-open corners [x0, x1) × [y0, y1), image pixels (the
 *              edge map and the static hint's query image, whose loops run
 *              from x0 to x1).
 * Header only, no dependencies. */
#ifndef TM_RECT_H
#define TM_RECT_H

typedef struct { int x, y, w, h; } tm_rect_t;
typedef struct { int x0, y0, x1, y1; } tm_box_t;

static inline int tm_rect_empty(tm_rect_t r) { return r.w <= 0 || r.h <= 0; }

static inline tm_rect_t tm_rect_union(tm_rect_t a, tm_rect_t b)
{
    if (tm_rect_empty(a)) return b;
    if (tm_rect_empty(b)) return a;
    int x0 = a.x < b.x ? a.x : b.x, y0 = a.y < b.y ? a.y : b.y;
    int ax1 = a.x + a.w, bx1 = b.x + b.w, ay1 = a.y + a.h, by1 = b.y + b.h;
    int x1 = ax1 > bx1 ? ax1 : bx1, y1 = ay1 > by1 ? ay1 : by1;
    return (tm_rect_t){ x0, y0, x1 - x0, y1 - y0 };
}

static inline tm_rect_t tm_rect_intersect(tm_rect_t a, tm_rect_t b)
{
    int x0 = a.x > b.x ? a.x : b.x, y0 = a.y > b.y ? a.y : b.y;
    int ax1 = a.x + a.w, bx1 = b.x + b.w, ay1 = a.y + a.h, by1 = b.y + b.h;
    int x1 = ax1 < bx1 ? ax1 : bx1, y1 = ay1 < by1 ? ay1 : by1;
    if (x1 <= x0 || y1 <= y0) return (tm_rect_t){ 0, 0, 0, 0 };
    return (tm_rect_t){ x0, y0, x1 - x0, y1 - y0 };
}

static inline int tm_rect_contains(tm_rect_t r, int x, int y)
{
    return x >= r.x && y >= r.y && x < r.x + r.w && y < r.y + r.h;
}

#endif
