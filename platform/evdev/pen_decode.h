/* pen_decode.h — turns evdev event frames (struct input_event) into the
 * core's pen events (tm_event_t), and maps device coordinates to the screen.
 *
 * One decoder per device.  It accumulates axis and button state and decides,
 * at every SYN_REPORT, whether the frame is a PEN_DOWN, PEN_MOVE, PEN_UP or
 * HOVER.  It is shared by the libevdev backend (input_evdev.c) and by the
 * evemu replay (platform/replay/input_replay.c), so a replayed recording and
 * a live pen decode identically.
 *
 * Handles: ABS_X/ABS_Y, or ABS_MT_POSITION_X/Y of the first touch for touch
 * screens without ABS_X (single touch); ABS_PRESSURE normalised by its range
 * (devices without pressure report 1.0 and no TM_EVF_HAS_PRESSURE);
 * ABS_TILT_X/Y in degrees; BTN_TOUCH; BTN_TOOL_PEN / _RUBBER (eraser) /
 * _FINGER and the other tool bits; BTN_STYLUS / BTN_STYLUS2 as flags.
 * A tool change while touching ends the stroke and starts a new one.
 * Palms: on a touch screen a contact whose ABS_MT_TOUCH_MAJOR (else
 * ABS_MT_WIDTH_MAJOR) exceeds TM_PALM_MM millimetres (by the axis's
 * resolution, else the position axes', else TM_PALM_RANGE_PERCENT of the
 * X range) is a palm: it never touches down, and a stroke it grew into
 * ends; it stays a palm until it lifts.
 *
 * Limits: no multi-touch gestures; relative devices (mice) are not decoded.
 * Depends on linux/input.h and app/tm_event.h only (no libevdev), and never
 * allocates: the decoder is a plain struct the caller owns. */
#ifndef TM_PEN_DECODE_H
#define TM_PEN_DECODE_H

#include <stdint.h>
#include <linux/input.h>
#include "tm_event.h"

/* Where the pen's area lands on the screen.  rotation (degrees clockwise,
 * 0/90/180/270) turns the device's axes before the area is applied: with 90,
 * the device point (u, v) (fractions of its range) lands at screen fraction
 * (1 - v, u) of the area, as for a pen display mounted turned 90° clockwise
 * (the convention of libinput's calibration matrices).  area is x0, y0, x1,
 * y1 as fractions of the screen; all zero means the whole screen. */
typedef struct {
    int screen_w, screen_h;
    int rotation;
    float area[4]; /* x0,y0,x1,y1 as screen fractions, default 0,0,1,1 */
} tm_pen_map_t;

/* One absolute axis as the device describes it. */
typedef struct {
    int32_t min, max;
    int32_t res;     /* units per mm (position) or per radian (tilt); 0: unknown */
    uint8_t present;
} tm_pen_axis_t;

/* What the device can report, from its description (libevdev, or the
 * evemu file's A:/B:/P: lines). */
typedef struct {
    tm_pen_axis_t x, y;        /* ABS_X/Y, or ABS_MT_POSITION_X/Y if use_mt */
    tm_pen_axis_t pressure;    /* ABS_PRESSURE (ABS_MT_PRESSURE if use_mt)  */
    tm_pen_axis_t tilt_x, tilt_y;
    uint8_t use_mt;            /* positions come from the MT slots          */
    uint8_t has_touch;         /* BTN_TOUCH exists                          */
    uint8_t has_tool;          /* some BTN_TOOL_* exists: proximity is known */
    uint8_t direct;            /* INPUT_PROP_DIRECT (pen display, touch screen) */
    uint8_t default_tool;      /* tm_device_tool_t when no BTN_TOOL_* says otherwise */
    tm_pen_axis_t major;       /* ABS_MT_TOUCH_MAJOR or _WIDTH_MAJOR (palms)  */
    uint16_t major_code;       /* which of the two (0: none)                 */
} tm_pen_caps_t;

#define TM_PALM_MM 20              /* a finger is 7-15 mm across, a palm 30+ */
#define TM_PALM_RANGE_PERCENT 8    /* of the X range, when no resolution says mm */

/* Most tm_event_t one input_event can produce (a tool change while
 * touching: PEN_UP then PEN_DOWN).  Callers keep this much room free. */
#define TM_PEN_DECODE_MAX_OUT 2

typedef struct {
    tm_pen_caps_t caps;
    tm_pen_map_t map;
    /* raw state as the device reported it */
    int32_t x, y, pressure, tilt_x, tilt_y;
    uint32_t tools;            /* bit per BTN_TOOL_* held (see pen_decode.c) */
    uint8_t touch, stylus, stylus2;
    uint8_t have_x, have_y;    /* a position has been seen since reset       */
    int mt_slot, mt_primary;   /* current MT slot; slot followed (-1: none)  */
    uint8_t mt_touch;          /* the followed slot has a tracking id        */
    uint8_t palm;              /* the followed contact is a palm             */
    int32_t palm_units;        /* contact size from which it is a palm (0: never) */
    uint8_t changed;           /* state changed since the last SYN_REPORT    */
    uint8_t dropping;          /* raw SYN_DROPPED: ignore to next SYN_REPORT */
    /* what the core has been told */
    uint8_t down;              /* PEN_DOWN sent and no PEN_UP yet            */
    uint8_t down_tool;
    tm_event_t last;           /* last pen event emitted (for a cancel)      */
    uint32_t frames, dropped;  /* statistics: frames decoded, SYN_DROPPED seen */
} tm_pen_decoder_t;

/* The whole screen, no rotation. */
void tm_pen_map_default(tm_pen_map_t *map, int screen_w, int screen_h);
/* Device fractions (u, v in 0..1, clamped) to framebuffer pixels. */
void tm_pen_map_apply(const tm_pen_map_t *map, float u, float v,
                      float *x, float *y);

void tm_pen_decode_init(tm_pen_decoder_t *d, const tm_pen_caps_t *caps,
                        const tm_pen_map_t *map);
void tm_pen_decode_set_map(tm_pen_decoder_t *d, const tm_pen_map_t *map);
/* Sets one axis or key value without producing events (the device's state
 * at open, as libevdev read it). */
void tm_pen_decode_seed(tm_pen_decoder_t *d, unsigned type, unsigned code,
                        int32_t value);
/* Feeds one event.  time_ms stamps what a SYN_REPORT emits.  Writes up to
 * TM_PEN_DECODE_MAX_OUT events to out (max must be at least that) and
 * returns how many.  A SYN_DROPPED given here means raw kernel semantics
 * (a recording): everything up to and including the next SYN_REPORT is
 * ignored.  The libevdev backend does not pass SYN_DROPPED: libevdev's
 * resync events already describe the true state. */
int  tm_pen_decode_event(tm_pen_decoder_t *d, const struct input_event *ev,
                         uint32_t time_ms, tm_event_t *out, int max);
/* 1 while a pen tool (BTN_TOOL_PEN, _RUBBER, _BRUSH, _PENCIL, _AIRBRUSH)
 * is in proximity, or a pen without tool bits touches. */
int  tm_pen_decode_pen_near(const tm_pen_decoder_t *d);
/* The device went away: if a stroke is open, writes one PEN_UP with
 * TM_EVF_CANCELLED at the last position and returns 1; resets the state. */
int  tm_pen_decode_cancel(tm_pen_decoder_t *d, uint32_t time_ms,
                          tm_event_t *out, int max);

#endif
