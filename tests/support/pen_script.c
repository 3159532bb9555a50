/* pen_script.c — see pen_script.h. */
#include "pen_script.h"

#include <math.h>
#include <string.h>

void ps_init(pen_script_t *ps, tm_app_t *app, uint32_t start_ms)
{
    memset(ps, 0, sizeof *ps);
    ps->app = app;
    ps->now = start_ms;
    ps->render_each = 1;
    tm_app_tick(app, ps->now);
    ps_render(ps);
}

void ps_render(pen_script_t *ps)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    ps->rects_total += tm_app_render(ps->app, rects, TM_MAX_DIRTY);
}

static void send(pen_script_t *ps, int type, int tool, float sx, float sy, float p)
{
    tm_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.type = (uint8_t)type;
    ev.tool = (uint8_t)tool;
    ev.x = sx;
    ev.y = sy;
    ev.pressure = p;
    ev.flags = TM_EVF_HAS_PRESSURE;
    ev.time_ms = ps->now;
    tm_app_event(ps->app, &ev);
    ps->now += 4;
    tm_app_tick(ps->app, ps->now);
    if (ps->render_each) ps_render(ps);
}

void ps_event(pen_script_t *ps, int type, int tool, float x, float y, float p)
{
    tm_xform_t xf = ps->app->layout.to_screen;
    send(ps, type, tool, xf.ox + x * xf.scale, xf.oy + y * xf.scale, p);
}

void ps_stroke(pen_script_t *ps, int tool, const float *xy, int n, float step, float p0, float p1)
{
    float total = 0;
    for (int i = 1; i < n; i++) total += hypotf(xy[2 * i] - xy[2 * i - 2], xy[2 * i + 1] - xy[2 * i - 1]);
    ps_event(ps, TM_EV_PEN_DOWN, tool, xy[0], xy[1], p0);
    float done = 0;
    for (int i = 1; i < n; i++) {
        float ax = xy[2 * i - 2], ay = xy[2 * i - 1], bx = xy[2 * i], by = xy[2 * i + 1];
        float len = hypotf(bx - ax, by - ay);
        int k = (int)ceilf(len / step);
        for (int j = 1; j <= k; j++) {
            float t = (float)j / (float)k;
            float d = done + len * t;
            float p = total > 0 ? p0 + (p1 - p0) * d / total : p0;
            ps_event(ps, TM_EV_PEN_MOVE, tool, ax + (bx - ax) * t, ay + (by - ay) * t, p);
        }
        done += len;
    }
    ps_event(ps, TM_EV_PEN_UP, tool, xy[2 * n - 2], xy[2 * n - 1], 0);
}

void ps_line(pen_script_t *ps, float x0, float y0, float x1, float y1)
{
    float xy[4] = { x0, y0, x1, y1 };
    ps_stroke(ps, TM_DEVICE_TOOL_PEN, xy, 2, 3.0f, 0.3f, 0.9f);
}

void ps_tap_button(pen_script_t *ps, int button)
{
    tm_rect_t r = ps->app->layout.buttons[button].r;
    float x = (float)r.x + (float)r.w / 2, y = (float)r.y + (float)r.h / 2;
    send(ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, x, y, 1);
    send(ps, TM_EV_PEN_UP, TM_DEVICE_TOOL_PEN, x, y, 0);
}

void ps_advance(pen_script_t *ps, uint32_t ms)
{
    for (uint32_t t = 0; t < ms; t += 16) {
        ps->now += 16;
        tm_app_tick(ps->app, ps->now);
        ps_render(ps);
    }
}
