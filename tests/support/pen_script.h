/* pen_script.h — drive the core like a person (style.md §17): pen down,
 * move, up in document coordinates, button taps, ticks of a virtual
 * clock; each step renders like the real loop. */
#ifndef TM_PEN_SCRIPT_H
#define TM_PEN_SCRIPT_H

#include "ui/app.h"

typedef struct {
    tm_app_t *app;
    uint32_t now;           /* virtual milliseconds */
    int render_each;        /* render after every event (as the loop does) */
    int rects_total;
} pen_script_t;

void ps_init(pen_script_t *ps, tm_app_t *app, uint32_t start_ms);
void ps_event(pen_script_t *ps, int type, int tool, float doc_x, float doc_y, float pressure);
/* A stroke through n points of a polyline, resampled every `step` doc units. */
void ps_stroke(pen_script_t *ps, int tool, const float *xy, int n, float step, float p0, float p1);
void ps_line(pen_script_t *ps, float x0, float y0, float x1, float y1);
void ps_tap_button(pen_script_t *ps, int button);
void ps_advance(pen_script_t *ps, uint32_t ms);   /* ticks every 16 ms */
void ps_render(pen_script_t *ps);

#endif
