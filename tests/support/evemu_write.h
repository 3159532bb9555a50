/* evemu_write.h — writes evemu recordings (the text format evemu-record
 * produces) from scripted pen actions, for tests that drive input like a
 * person (style.md §17).
 *
 * A file is "# EVEMU 1.3", evemu-describe's comment block, the N:, I:, P:,
 * B:, A: description lines, then one "E: sec.usec type code value" line per
 * event.  Every action below writes one complete frame (ending in
 * SYN_REPORT) and advances the recorded clock by the frame interval
 * (default 5 ms, a 200 Hz pen).  Coordinates are device units; the
 * *_f helpers take fractions of the device range (0..1; values outside
 * are allowed and stay out of range in the file, to test clamping).
 *
 * Extensions: evemu_writer_vanish() writes TM_REPLAY_VANISH_MARKER (a
 * comment evemu tools skip) that the fake device and the replay treat as
 * "the device was unplugged here".
 *
 * Limits: one tool in proximity at a time; touch screens get slot 0 only.
 * Depends on stdio and libevdev's name tables (for the comments). */
#ifndef TM_EVEMU_WRITE_H
#define TM_EVEMU_WRITE_H

#include <stdint.h>
#include <stdio.h>

typedef struct {
    uint16_t code;
    int32_t min, max, fuzz, flat, res;
} evemu_abs_t;

/* A device description, as evemu-describe would print it. */
typedef struct {
    const char *name;
    uint16_t bustype, vendor, product, version;
    uint32_t props;            /* bit i set: INPUT_PROP i */
    const uint16_t *keys; int nkeys;
    const evemu_abs_t *abs; int nabs;
    const uint16_t *rels; int nrels;
    const uint16_t *mscs; int nmscs;
} evemu_desc_t;

/* A Wacom-like pen: ABS_X 0..31496, ABS_Y 0..19685 (200 units/mm),
 * ABS_PRESSURE 0..2047, ABS_TILT_X/Y -64..63 (57 units/radian), BTN_TOOL_PEN,
 * BTN_TOOL_RUBBER, BTN_TOUCH, BTN_STYLUS, BTN_STYLUS2, MSC_SERIAL. */
const evemu_desc_t *evemu_desc_pen(void);
/* A resistive pen display: INPUT_PROP_DIRECT, ABS_X/Y 0..4095, BTN_TOUCH,
 * no pressure, no tool bits. */
const evemu_desc_t *evemu_desc_pen_no_pressure(void);
/* A multi-touch screen: INPUT_PROP_DIRECT, ABS_MT_SLOT 0..9,
 * ABS_MT_POSITION_X/Y 0..4095, ABS_MT_TRACKING_ID, BTN_TOUCH, no ABS_X. */
const evemu_desc_t *evemu_desc_touchscreen(void);
/* A keyboard and a mouse: devices the pen backend must skip. */
const evemu_desc_t *evemu_desc_keyboard(void);
const evemu_desc_t *evemu_desc_mouse(void);

/* Writes the header and description lines.  Returns 0 or -1. */
int evemu_desc_write(const evemu_desc_t *d, FILE *fp);

typedef struct evemu_writer evemu_writer_t;

/* Creates path and writes the description; NULL on failure. */
evemu_writer_t *evemu_writer_open(const char *path, const evemu_desc_t *d);
/* Same on a stream the caller keeps (not closed by evemu_writer_close). */
evemu_writer_t *evemu_writer_new(FILE *fp, const evemu_desc_t *d);
/* Flushes and frees; 0 when every write succeeded. */
int evemu_writer_close(evemu_writer_t *w);

void     evemu_writer_set_frame_ms(evemu_writer_t *w, uint32_t ms);
void     evemu_writer_wait(evemu_writer_t *w, uint32_t ms);
uint32_t evemu_writer_time_ms(const evemu_writer_t *w);
long     evemu_writer_count(const evemu_writer_t *w);   /* E: lines so far */
void     evemu_writer_comment(evemu_writer_t *w, const char *text);

/* Raw events at the current time; evemu_writer_syn ends the frame. */
void evemu_writer_event(evemu_writer_t *w, unsigned type, unsigned code, int value);
void evemu_writer_syn(evemu_writer_t *w);

/* The tool the next actions use: BTN_TOOL_PEN (default), BTN_TOOL_RUBBER,
 * BTN_TOOL_FINGER.  Changing it while in proximity leaves proximity first. */
void evemu_writer_tool(evemu_writer_t *w, unsigned btn_tool);
void evemu_writer_tilt(evemu_writer_t *w, int tilt_x, int tilt_y);     /* next frames */
void evemu_writer_buttons(evemu_writer_t *w, int stylus, int stylus2); /* next frames */
void evemu_writer_hover(evemu_writer_t *w, int x, int y);   /* enters proximity */
void evemu_writer_down(evemu_writer_t *w, int x, int y, int pressure);
void evemu_writer_move(evemu_writer_t *w, int x, int y, int pressure);
void evemu_writer_up(evemu_writer_t *w);                    /* stays in proximity */
void evemu_writer_leave(evemu_writer_t *w);                 /* out of proximity */
/* A SYN_DROPPED event, as the kernel inserts when a client falls behind. */
void evemu_writer_syn_dropped(evemu_writer_t *w);
/* The device-vanished marker (see the file comment). */
void evemu_writer_vanish(evemu_writer_t *w);

/* Fractions of the device range to device units. */
int evemu_writer_dev_x(const evemu_writer_t *w, float fx);
int evemu_writer_dev_y(const evemu_writer_t *w, float fy);
int evemu_writer_dev_p(const evemu_writer_t *w, float p);
void evemu_writer_hover_f(evemu_writer_t *w, float fx, float fy);
void evemu_writer_down_f(evemu_writer_t *w, float fx, float fy, float p);
void evemu_writer_move_f(evemu_writer_t *w, float fx, float fy, float p);
/* down at (fx0, fy0), steps moves to (fx1, fy1) with pressure going
 * linearly p0 → p1, then up. */
void evemu_writer_stroke_f(evemu_writer_t *w, float fx0, float fy0, float fx1,
                           float fy1, int steps, float p0, float p1);

#endif
