/* pen_decode.c — evdev frames to pen events; see pen_decode.h.
 *
 * State is accumulated event by event and judged only at SYN_REPORT, as the
 * kernel's protocol asks (an axis and the button that goes with it arrive in
 * the same frame, in no fixed order).  No allocation, no libevdev. */
#include "pen_decode.h"

#include <string.h>

/* BTN_TOOL_* codes are contiguous from BTN_TOOL_PEN to BTN_TOOL_QUINTTAP,
 * then BTN_TOOL_DOUBLETAP..QUADTAP after BTN_STYLUS2: one bit each. */
static int tool_bit(unsigned code)
{
    if (code >= BTN_TOOL_PEN && code <= BTN_TOOL_QUINTTAP)
        return (int)(code - BTN_TOOL_PEN);
    if (code >= BTN_TOOL_DOUBLETAP && code <= BTN_TOOL_QUADTAP)
        return 9 + (int)(code - BTN_TOOL_DOUBLETAP);
    return -1;
}

#define TOOL_MASK(code) (1u << tool_bit(code))

static float clamp01(float v)
{
    return v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
}

static float axis_fraction(const tm_pen_axis_t *a, int32_t v)
{
    if (a->max <= a->min) return 0.0f;
    return clamp01((float)((double)v - a->min) / (float)((double)a->max - a->min));
}

/* Degrees.  With a resolution the kernel's unit is 1/res radian; without
 * one we assume the range spans ±64° (what Wacom tablets report). */
static float axis_degrees(const tm_pen_axis_t *a, int32_t v)
{
    if (!a->present) return 0.0f;
    if (a->res > 0) return (float)v / (float)a->res * 57.2957795f;
    double centre = ((double)a->min + a->max) / 2.0, half = ((double)a->max - a->min) / 2.0;
    if (half <= 0.0) return 0.0f;
    double deg = (v - centre) / half * 64.0;
    return (float)(deg < -90.0 ? -90.0 : deg > 90.0 ? 90.0 : deg);
}

static int norm_rotation(int r)
{
    r %= 360;
    if (r < 0) r += 360;
    /* only quarter turns make sense for a rectangular pen area */
    return (r + 45) / 90 % 4 * 90;
}

void tm_pen_map_default(tm_pen_map_t *map, int screen_w, int screen_h)
{
    memset(map, 0, sizeof *map);
    map->screen_w = screen_w;
    map->screen_h = screen_h;
    map->area[2] = map->area[3] = 1.0f;
}

void tm_pen_map_apply(const tm_pen_map_t *map, float u, float v,
                      float *x, float *y)
{
    float sx, sy;
    u = clamp01(u);
    v = clamp01(v);
    switch (norm_rotation(map->rotation)) {
    case 90:  sx = 1.0f - v; sy = u;        break;
    case 180: sx = 1.0f - u; sy = 1.0f - v; break;
    case 270: sx = v;        sy = 1.0f - u; break;
    default:  sx = u;        sy = v;        break;
    }
    float ax0 = clamp01(map->area[0]), ay0 = clamp01(map->area[1]);
    float ax1 = clamp01(map->area[2]), ay1 = clamp01(map->area[3]);
    if (!(ax1 > ax0) || !(ay1 > ay0)) { ax0 = ay0 = 0.0f; ax1 = ay1 = 1.0f; }
    float w = (float)(map->screen_w > 1 ? map->screen_w : 1);
    float h = (float)(map->screen_h > 1 ? map->screen_h : 1);
    /* the device's last unit lands on the area's last pixel, not past it */
    float spanx = (ax1 - ax0) * w - 1.0f, spany = (ay1 - ay0) * h - 1.0f;
    if (spanx < 0.0f) spanx = 0.0f;
    if (spany < 0.0f) spany = 0.0f;
    float px = ax0 * w + sx * spanx, py = ay0 * h + sy * spany;
    *x = px < 0.0f ? 0.0f : px > w - 1.0f ? w - 1.0f : px;
    *y = py < 0.0f ? 0.0f : py > h - 1.0f ? h - 1.0f : py;
}

/* Contact size from which a touch is a palm, in the size axis's units. */
static int32_t palm_units(const tm_pen_caps_t *c)
{
    if (!c->use_mt || !c->major_code || !c->major.present) return 0;
    int32_t per_mm = c->major.res > 0 ? c->major.res : c->x.res;
    if (per_mm > 0) return per_mm * TM_PALM_MM;
    int64_t range = (int64_t)c->x.max - c->x.min;
    return range > 0 ? (int32_t)(range * TM_PALM_RANGE_PERCENT / 100) : 0;
}

void tm_pen_decode_init(tm_pen_decoder_t *d, const tm_pen_caps_t *caps,
                        const tm_pen_map_t *map)
{
    memset(d, 0, sizeof *d);
    d->caps = *caps;
    d->map = *map;
    d->mt_primary = -1;
    d->palm_units = palm_units(caps);
}

void tm_pen_decode_set_map(tm_pen_decoder_t *d, const tm_pen_map_t *map)
{
    d->map = *map;
}

/* Applies one value; returns 1 when the state changed. */
static int apply(tm_pen_decoder_t *d, unsigned type, unsigned code, int32_t v)
{
    const tm_pen_caps_t *c = &d->caps;
#define SET(field, val) do { if ((field) != (val)) { (field) = (val); return 1; } return 0; } while (0)
    if (type == EV_ABS) {
        switch (code) {
        case ABS_X: if (c->use_mt) return 0; d->have_x = 1; SET(d->x, v);
        case ABS_Y: if (c->use_mt) return 0; d->have_y = 1; SET(d->y, v);
        case ABS_PRESSURE: if (c->use_mt) return 0; SET(d->pressure, v);
        case ABS_TILT_X: SET(d->tilt_x, v);
        case ABS_TILT_Y: SET(d->tilt_y, v);
        case ABS_MT_SLOT: d->mt_slot = v; return 0;
        case ABS_MT_TRACKING_ID:
            if (v >= 0 && d->mt_primary < 0) {
                d->mt_primary = d->mt_slot;
                d->mt_touch = 1;
                return 1;
            }
            if (v < 0 && d->mt_slot == d->mt_primary) {
                d->mt_primary = -1;
                d->mt_touch = 0;
                d->palm = 0;
                return 1;
            }
            return 0;
        case ABS_MT_TOUCH_MAJOR:
        case ABS_MT_WIDTH_MAJOR:
            if (code != c->major_code || d->mt_slot != d->mt_primary || d->palm || !d->palm_units) return 0;
            if (v <= d->palm_units) return 0;
            d->palm = 1;
            return 1;
        case ABS_MT_POSITION_X:
            if (!c->use_mt || d->mt_slot != d->mt_primary) return 0;
            d->have_x = 1; SET(d->x, v);
        case ABS_MT_POSITION_Y:
            if (!c->use_mt || d->mt_slot != d->mt_primary) return 0;
            d->have_y = 1; SET(d->y, v);
        case ABS_MT_PRESSURE:
            if (!c->use_mt || d->mt_slot != d->mt_primary) return 0;
            SET(d->pressure, v);
        default: return 0;
        }
    }
    if (type == EV_KEY) {
        uint8_t on = v != 0;
        switch (code) {
        case BTN_TOUCH: SET(d->touch, on);
        case BTN_STYLUS: SET(d->stylus, on);
        case BTN_STYLUS2: SET(d->stylus2, on);
        default: {
            int bit = tool_bit(code);
            if (bit < 0) return 0;
            uint32_t tools = on ? d->tools | (1u << bit) : d->tools & ~(1u << bit);
            SET(d->tools, tools);
        }
        }
    }
#undef SET
    return 0;
}

void tm_pen_decode_seed(tm_pen_decoder_t *d, unsigned type, unsigned code,
                        int32_t value)
{
    (void)apply(d, type, code, value);
}

static uint8_t current_tool(const tm_pen_decoder_t *d)
{
    uint32_t t = d->tools;
    if (t & TOOL_MASK(BTN_TOOL_RUBBER)) return TM_DEVICE_TOOL_ERASER;
    if (t & (TOOL_MASK(BTN_TOOL_PEN) | TOOL_MASK(BTN_TOOL_BRUSH) |
             TOOL_MASK(BTN_TOOL_PENCIL) | TOOL_MASK(BTN_TOOL_AIRBRUSH)))
        return TM_DEVICE_TOOL_PEN;
    if (t & (TOOL_MASK(BTN_TOOL_MOUSE) | TOOL_MASK(BTN_TOOL_LENS)))
        return TM_DEVICE_TOOL_MOUSE;
    if (t) return TM_DEVICE_TOOL_TOUCH;
    return d->caps.default_tool;
}

static int is_touching(const tm_pen_decoder_t *d)
{
    const tm_pen_caps_t *c = &d->caps;
    if (d->palm) return 0;
    if (c->use_mt) return c->has_touch ? d->touch && d->mt_touch : d->mt_touch;
    if (c->has_touch) return d->touch;
    /* no BTN_TOUCH: pressure above its floor is contact */
    if (c->pressure.present) return d->pressure > c->pressure.min;
    return c->has_tool ? d->tools != 0 : 0;
}

static void fill(const tm_pen_decoder_t *d, tm_event_t *e, uint8_t type,
                 uint8_t tool, uint32_t t)
{
    const tm_pen_caps_t *c = &d->caps;
    memset(e, 0, sizeof *e);
    e->type = type;
    e->tool = tool;
    tm_pen_map_apply(&d->map, axis_fraction(&c->x, d->x),
                     axis_fraction(&c->y, d->y), &e->x, &e->y);
    if (c->pressure.present) {
        e->flags |= TM_EVF_HAS_PRESSURE;
        e->pressure = axis_fraction(&c->pressure, d->pressure);
    } else {
        e->pressure = 1.0f;
    }
    if (type == TM_EV_PEN_UP) e->pressure = 0.0f;
    e->tilt_x = axis_degrees(&c->tilt_x, d->tilt_x);
    e->tilt_y = axis_degrees(&c->tilt_y, d->tilt_y);
    if (d->stylus) e->flags |= TM_EVF_BARREL1;
    if (d->stylus2) e->flags |= TM_EVF_BARREL2;
    e->time_ms = t;
}

static int decode_frame(tm_pen_decoder_t *d, uint32_t t, tm_event_t *out, int max)
{
    int n = 0;
    d->frames++;
    if (!d->have_x || !d->have_y) { d->changed = 0; return 0; }
    int touching = is_touching(d);
    uint8_t tool = current_tool(d);
    int prox = d->caps.has_tool ? d->tools != 0 : touching;

    int lifted = 0;
    if (d->down && (!touching || tool != d->down_tool) && n < max) {
        fill(d, &out[n], TM_EV_PEN_UP, d->down_tool, t);
        d->last = out[n++];
        d->down = 0;
        lifted = 1;
    }
    if (touching && !d->down && n < max) {
        fill(d, &out[n], TM_EV_PEN_DOWN, tool, t);
        d->last = out[n++];
        d->down = 1;
        d->down_tool = tool;
    } else if (touching && d->down && d->changed && n < max) {
        fill(d, &out[n], TM_EV_PEN_MOVE, tool, t);
        d->last = out[n++];
    } else if (!touching && !lifted && prox && d->changed && n < max) {
        /* (the PEN_UP already says where the pen is) */
        fill(d, &out[n], TM_EV_HOVER, tool, t);
        out[n].pressure = 0.0f;
        d->last = out[n++];
    }
    d->changed = 0;
    return n;
}

int tm_pen_decode_event(tm_pen_decoder_t *d, const struct input_event *ev,
                        uint32_t time_ms, tm_event_t *out, int max)
{
    if (ev->type == EV_SYN) {
        if (ev->code == SYN_DROPPED) {
            d->dropped++;
            d->dropping = 1;
            return 0;
        }
        if (ev->code != SYN_REPORT) return 0;
        if (d->dropping) {
            /* the frame that held the drop is incomplete: skip it, but keep
             * what it changed so the next frame reports the new state */
            d->dropping = 0;
            return 0;
        }
        return decode_frame(d, time_ms, out, max);
    }
    if (apply(d, ev->type, ev->code, ev->value)) d->changed = 1;
    return 0;
}

int tm_pen_decode_pen_near(const tm_pen_decoder_t *d)
{
    uint32_t pens = TOOL_MASK(BTN_TOOL_PEN) | TOOL_MASK(BTN_TOOL_RUBBER) | TOOL_MASK(BTN_TOOL_BRUSH) |
                    TOOL_MASK(BTN_TOOL_PENCIL) | TOOL_MASK(BTN_TOOL_AIRBRUSH);
    if (d->tools & pens) return 1;
    return !d->caps.has_tool && d->caps.default_tool == TM_DEVICE_TOOL_PEN && d->down;
}

int tm_pen_decode_cancel(tm_pen_decoder_t *d, uint32_t time_ms,
                         tm_event_t *out, int max)
{
    int n = 0;
    if (d->down && max > 0) {
        out[0] = d->last;
        out[0].type = TM_EV_PEN_UP;
        out[0].tool = d->down_tool;
        out[0].flags |= TM_EVF_CANCELLED;
        out[0].pressure = 0.0f;
        out[0].time_ms = time_ms;
        n = 1;
    }
    tm_pen_caps_t caps = d->caps;
    tm_pen_map_t map = d->map;
    uint32_t frames = d->frames, dropped = d->dropped;
    tm_pen_decode_init(d, &caps, &map);
    d->frames = frames;
    d->dropped = dropped;
    return n;
}
