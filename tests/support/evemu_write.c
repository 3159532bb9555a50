/* evemu_write.c — scripted evemu recordings; see evemu_write.h. */
#include "evemu_write.h"

#include <stdlib.h>
#include <string.h>
#include <linux/input.h>
#include <libevdev/libevdev.h>
#include "replay/input_replay.h"

#define N_OF(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* ---- device descriptions --------------------------------------------- */
static const uint16_t pen_keys[] = { BTN_TOOL_PEN, BTN_TOOL_RUBBER, BTN_TOUCH,
                                     BTN_STYLUS, BTN_STYLUS2 };
static const evemu_abs_t pen_abs[] = {
    { ABS_X, 0, 31496, 4, 0, 200 },
    { ABS_Y, 0, 19685, 4, 0, 200 },
    { ABS_PRESSURE, 0, 2047, 0, 0, 0 },
    { ABS_DISTANCE, 0, 63, 0, 0, 0 },
    { ABS_TILT_X, -64, 63, 0, 0, 57 },
    { ABS_TILT_Y, -64, 63, 0, 0, 57 },
};
static const uint16_t pen_mscs[] = { MSC_SERIAL };
static const evemu_desc_t desc_pen = {
    "Wacom Intuos Pro M Pen", 0x03, 0x056a, 0x0357, 0x0110, 0,
    pen_keys, N_OF(pen_keys), pen_abs, N_OF(pen_abs), NULL, 0, pen_mscs, N_OF(pen_mscs)
};

static const uint16_t res_keys[] = { BTN_TOUCH };
static const evemu_abs_t res_abs[] = {
    { ABS_X, 0, 4095, 0, 0, 0 },
    { ABS_Y, 0, 4095, 0, 0, 0 },
};
static const evemu_desc_t desc_pen_np = {
    "Resistive Pen Display", 0x18, 0x0eef, 0x0001, 0x0100, 1u << INPUT_PROP_DIRECT,
    res_keys, N_OF(res_keys), res_abs, N_OF(res_abs), NULL, 0, NULL, 0
};

static const uint16_t ts_keys[] = { BTN_TOUCH };
static const evemu_abs_t ts_abs[] = {
    { ABS_MT_SLOT, 0, 9, 0, 0, 0 },
    { ABS_MT_POSITION_X, 0, 4095, 0, 0, 10 },
    { ABS_MT_POSITION_Y, 0, 4095, 0, 0, 10 },
    { ABS_MT_TRACKING_ID, 0, 65535, 0, 0, 0 },
};
static const evemu_desc_t desc_ts = {
    "Goodix Capacitive TouchScreen", 0x18, 0x0416, 0x038f, 0x1060, 1u << INPUT_PROP_DIRECT,
    ts_keys, N_OF(ts_keys), ts_abs, N_OF(ts_abs), NULL, 0, NULL, 0
};

static const uint16_t kbd_keys[] = { KEY_ESC, KEY_1, KEY_2, KEY_Q, KEY_W, KEY_A,
                                     KEY_S, KEY_Z, KEY_ENTER, KEY_SPACE };
static const uint16_t kbd_mscs[] = { MSC_SCAN };
static const evemu_desc_t desc_kbd = {
    "AT Translated Set 2 keyboard", 0x11, 0x0001, 0x0001, 0xab41, 0,
    kbd_keys, N_OF(kbd_keys), NULL, 0, NULL, 0, kbd_mscs, N_OF(kbd_mscs)
};

static const uint16_t mouse_keys[] = { BTN_LEFT, BTN_RIGHT, BTN_MIDDLE };
static const uint16_t mouse_rels[] = { REL_X, REL_Y, REL_WHEEL };
static const evemu_desc_t desc_mouse = {
    "Logitech USB Optical Mouse", 0x03, 0x046d, 0xc077, 0x0111, 1u << INPUT_PROP_POINTER,
    mouse_keys, N_OF(mouse_keys), NULL, 0, mouse_rels, N_OF(mouse_rels), NULL, 0
};

const evemu_desc_t *evemu_desc_pen(void) { return &desc_pen; }
const evemu_desc_t *evemu_desc_pen_no_pressure(void) { return &desc_pen_np; }
const evemu_desc_t *evemu_desc_touchscreen(void) { return &desc_ts; }
const evemu_desc_t *evemu_desc_keyboard(void) { return &desc_kbd; }
const evemu_desc_t *evemu_desc_mouse(void) { return &desc_mouse; }

static void mask_set(unsigned char *m, unsigned bit) { m[bit / 8] |= (unsigned char)(1u << (bit % 8)); }

/* One B: line per 8 bytes of the type's bit mask, as evemu writes them. */
static void write_mask(FILE *fp, unsigned type, unsigned max, const uint16_t *codes, int n)
{
    unsigned char m[(KEY_MAX + 1 + 63) / 8];
    memset(m, 0, sizeof m);
    for (int i = 0; i < n; i++) mask_set(m, codes[i]);
    unsigned bytes = (max + 1 + 7) / 8;
    for (unsigned i = 0; i < bytes; i += 8)
        fprintf(fp, "B: %02x %02x %02x %02x %02x %02x %02x %02x %02x\n", type,
                m[i], m[i + 1], m[i + 2], m[i + 3], m[i + 4], m[i + 5], m[i + 6], m[i + 7]);
}

int evemu_desc_write(const evemu_desc_t *d, FILE *fp)
{
    fprintf(fp, "# EVEMU 1.3\n");
    fprintf(fp, "# Input device name: \"%s\"\n", d->name);
    fprintf(fp, "# Input device ID: bus %#04x vendor %#04x product %#04x version %#04x\n",
            d->bustype, d->vendor, d->product, d->version);
    fprintf(fp, "# Written by TraceMove's tests/support/evemu_write.c\n");
    fprintf(fp, "# Supported events:\n");
    for (int i = 0; i < d->nabs; i++)
        fprintf(fp, "#   EV_ABS %-20s min %d max %d res %d\n",
                libevdev_event_code_get_name(EV_ABS, d->abs[i].code),
                d->abs[i].min, d->abs[i].max, d->abs[i].res);
    for (int i = 0; i < d->nkeys; i++)
        fprintf(fp, "#   EV_KEY %s\n", libevdev_event_code_get_name(EV_KEY, d->keys[i]));
    fprintf(fp, "N: %s\n", d->name);
    fprintf(fp, "I: %04x %04x %04x %04x\n", d->bustype, d->vendor, d->product, d->version);
    unsigned char p[8] = { 0 };
    for (unsigned b = 0; b < 32; b++)
        if (d->props & (1u << b)) mask_set(p, b);
    fprintf(fp, "P: %02x %02x %02x %02x %02x %02x %02x %02x\n",
            p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]);
    fprintf(fp, "B: 00 0b 00 00 00 00 00 00 00\n");   /* SYN_REPORT, SYN_CONFIG, SYN_DROPPED */
    if (d->nkeys) write_mask(fp, EV_KEY, KEY_MAX, d->keys, d->nkeys);
    if (d->nrels) write_mask(fp, EV_REL, REL_MAX, d->rels, d->nrels);
    if (d->nabs) {
        uint16_t codes[ABS_CNT];
        for (int i = 0; i < d->nabs; i++) codes[i] = d->abs[i].code;
        write_mask(fp, EV_ABS, ABS_MAX, codes, d->nabs);
    }
    if (d->nmscs) write_mask(fp, EV_MSC, MSC_MAX, d->mscs, d->nmscs);
    for (int i = 0; i < d->nabs; i++)
        fprintf(fp, "A: %02x %d %d %d %d %d\n", d->abs[i].code, d->abs[i].min,
                d->abs[i].max, d->abs[i].fuzz, d->abs[i].flat, d->abs[i].res);
    return ferror(fp) ? -1 : 0;
}

/* ---- the writer ---------------------------------------------------- */
struct evemu_writer {
    FILE *fp;
    int own_fp;
    const evemu_desc_t *d;
    uint64_t t_us;
    uint32_t frame_us;
    long count;
    int has_x, has_mt, has_pressure, has_tilt, has_touch, has_tools, has_serial;
    evemu_abs_t ax, ay, ap;
    unsigned tool;          /* BTN_TOOL_* for the next actions */
    unsigned in_prox;       /* BTN_TOOL_* held now, 0 if none */
    int touching, tracking_id, slot_set;
    int tilt_x, tilt_y, stylus, stylus2;
    int fail;
};

static const evemu_abs_t *desc_abs(const evemu_desc_t *d, unsigned code)
{
    for (int i = 0; i < d->nabs; i++)
        if (d->abs[i].code == code) return &d->abs[i];
    return NULL;
}

static int desc_key(const evemu_desc_t *d, unsigned code)
{
    for (int i = 0; i < d->nkeys; i++)
        if (d->keys[i] == code) return 1;
    return 0;
}

evemu_writer_t *evemu_writer_new(FILE *fp, const evemu_desc_t *d)
{
    evemu_writer_t *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->fp = fp;
    w->d = d;
    w->frame_us = 5000;
    w->tool = BTN_TOOL_PEN;
    const evemu_abs_t *a;
    if ((a = desc_abs(d, ABS_X)) && desc_abs(d, ABS_Y)) {
        w->has_x = 1;
        w->ax = *a;
        w->ay = *desc_abs(d, ABS_Y);
    } else if ((a = desc_abs(d, ABS_MT_POSITION_X)) && desc_abs(d, ABS_MT_POSITION_Y)) {
        w->has_mt = 1;
        w->ax = *a;
        w->ay = *desc_abs(d, ABS_MT_POSITION_Y);
    }
    if ((a = desc_abs(d, ABS_PRESSURE))) { w->has_pressure = 1; w->ap = *a; }
    w->has_tilt = desc_abs(d, ABS_TILT_X) != NULL;
    w->has_touch = desc_key(d, BTN_TOUCH);
    w->has_tools = desc_key(d, BTN_TOOL_PEN) || desc_key(d, BTN_TOOL_FINGER);
    for (int i = 0; i < d->nmscs; i++) w->has_serial |= d->mscs[i] == MSC_SERIAL;
    if (evemu_desc_write(d, fp) < 0) w->fail = 1;
    return w;
}

evemu_writer_t *evemu_writer_open(const char *path, const evemu_desc_t *d)
{
    FILE *fp = fopen(path, "w");
    if (!fp) return NULL;
    evemu_writer_t *w = evemu_writer_new(fp, d);
    if (!w) { fclose(fp); return NULL; }
    w->own_fp = 1;
    return w;
}

int evemu_writer_close(evemu_writer_t *w)
{
    if (!w) return -1;
    int rc = w->fail || fflush(w->fp) != 0 || ferror(w->fp) ? -1 : 0;
    if (w->own_fp && fclose(w->fp) != 0) rc = -1;
    free(w);
    return rc;
}

void evemu_writer_set_frame_ms(evemu_writer_t *w, uint32_t ms) { w->frame_us = ms * 1000u; }
void evemu_writer_wait(evemu_writer_t *w, uint32_t ms) { w->t_us += (uint64_t)ms * 1000u; }
uint32_t evemu_writer_time_ms(const evemu_writer_t *w) { return (uint32_t)(w->t_us / 1000u); }
long evemu_writer_count(const evemu_writer_t *w) { return w->count; }

void evemu_writer_comment(evemu_writer_t *w, const char *text)
{
    fprintf(w->fp, "# %s\n", text);
}

void evemu_writer_event(evemu_writer_t *w, unsigned type, unsigned code, int value)
{
    const char *tn = libevdev_event_type_get_name(type);
    const char *cn = libevdev_event_code_get_name(type, code);
    /* the layout evemu-record uses, its comment included */
    if (fprintf(w->fp, "E: %lu.%06u %04x %04x %04d\t# %s / %-20s %d\n",
                (unsigned long)(w->t_us / 1000000u), (unsigned)(w->t_us % 1000000u),
                type, code, value, tn ? tn : "?", cn ? cn : "?", value) < 0)
        w->fail = 1;
    w->count++;
}

void evemu_writer_syn(evemu_writer_t *w)
{
    evemu_writer_event(w, EV_SYN, SYN_REPORT, 0);
    w->t_us += w->frame_us;
}

static void write_position(evemu_writer_t *w, int x, int y)
{
    if (w->has_x) {
        evemu_writer_event(w, EV_ABS, ABS_X, x);
        evemu_writer_event(w, EV_ABS, ABS_Y, y);
    } else if (w->has_mt) {
        evemu_writer_event(w, EV_ABS, ABS_MT_POSITION_X, x);
        evemu_writer_event(w, EV_ABS, ABS_MT_POSITION_Y, y);
    }
}

static void write_extras(evemu_writer_t *w)
{
    if (w->has_tilt) {
        evemu_writer_event(w, EV_ABS, ABS_TILT_X, w->tilt_x);
        evemu_writer_event(w, EV_ABS, ABS_TILT_Y, w->tilt_y);
    }
    if (desc_key(w->d, BTN_STYLUS)) evemu_writer_event(w, EV_KEY, BTN_STYLUS, w->stylus);
    if (desc_key(w->d, BTN_STYLUS2)) evemu_writer_event(w, EV_KEY, BTN_STYLUS2, w->stylus2);
}

/* Entering proximity: the tool bit (and Wacom's serial) in the frame. */
static void enter_prox(evemu_writer_t *w)
{
    if (w->in_prox || !w->has_tools || !desc_key(w->d, w->tool)) return;
    evemu_writer_event(w, EV_KEY, w->tool, 1);
    if (w->has_serial) evemu_writer_event(w, EV_MSC, MSC_SERIAL, 0x12c0a1);
    w->in_prox = w->tool;
}

void evemu_writer_tool(evemu_writer_t *w, unsigned btn_tool)
{
    if (w->in_prox && w->in_prox != btn_tool) evemu_writer_leave(w);
    w->tool = btn_tool;
}

void evemu_writer_tilt(evemu_writer_t *w, int tx, int ty) { w->tilt_x = tx; w->tilt_y = ty; }
void evemu_writer_buttons(evemu_writer_t *w, int s1, int s2) { w->stylus = s1; w->stylus2 = s2; }

void evemu_writer_hover(evemu_writer_t *w, int x, int y)
{
    if (w->touching) evemu_writer_up(w);
    enter_prox(w);
    write_position(w, x, y);
    if (w->has_pressure) evemu_writer_event(w, EV_ABS, ABS_PRESSURE, 0);
    write_extras(w);
    evemu_writer_syn(w);
}

void evemu_writer_down(evemu_writer_t *w, int x, int y, int pressure)
{
    enter_prox(w);
    if (w->has_mt) {
        if (!w->slot_set) { evemu_writer_event(w, EV_ABS, ABS_MT_SLOT, 0); w->slot_set = 1; }
        evemu_writer_event(w, EV_ABS, ABS_MT_TRACKING_ID, ++w->tracking_id);
    }
    write_position(w, x, y);
    if (w->has_pressure) evemu_writer_event(w, EV_ABS, ABS_PRESSURE, pressure);
    write_extras(w);
    if (w->has_touch) evemu_writer_event(w, EV_KEY, BTN_TOUCH, 1);
    w->touching = 1;
    evemu_writer_syn(w);
}

void evemu_writer_move(evemu_writer_t *w, int x, int y, int pressure)
{
    if (!w->touching) { evemu_writer_down(w, x, y, pressure); return; }
    write_position(w, x, y);
    if (w->has_pressure) evemu_writer_event(w, EV_ABS, ABS_PRESSURE, pressure);
    write_extras(w);
    evemu_writer_syn(w);
}

void evemu_writer_up(evemu_writer_t *w)
{
    if (!w->touching) return;
    if (w->has_mt) evemu_writer_event(w, EV_ABS, ABS_MT_TRACKING_ID, -1);
    if (w->has_pressure) evemu_writer_event(w, EV_ABS, ABS_PRESSURE, 0);
    if (w->has_touch) evemu_writer_event(w, EV_KEY, BTN_TOUCH, 0);
    w->touching = 0;
    evemu_writer_syn(w);
}

void evemu_writer_leave(evemu_writer_t *w)
{
    if (w->touching) evemu_writer_up(w);
    if (!w->in_prox) return;
    evemu_writer_event(w, EV_KEY, w->in_prox, 0);
    if (w->has_serial) evemu_writer_event(w, EV_MSC, MSC_SERIAL, 0x12c0a1);
    w->in_prox = 0;
    evemu_writer_syn(w);
}

void evemu_writer_syn_dropped(evemu_writer_t *w)
{
    evemu_writer_event(w, EV_SYN, SYN_DROPPED, 0);
}

void evemu_writer_vanish(evemu_writer_t *w)
{
    fprintf(w->fp, "%s\n", TM_REPLAY_VANISH_MARKER);
    /* a replugged device starts from nothing */
    w->touching = 0;
    w->in_prox = 0;
    w->slot_set = 0;
}

static int frac_to_dev(const evemu_abs_t *a, float f)
{
    double v = a->min + (double)f * ((double)a->max - a->min);
    return (int)(v < 0 ? v - 0.5 : v + 0.5);
}

int evemu_writer_dev_x(const evemu_writer_t *w, float fx) { return frac_to_dev(&w->ax, fx); }
int evemu_writer_dev_y(const evemu_writer_t *w, float fy) { return frac_to_dev(&w->ay, fy); }
int evemu_writer_dev_p(const evemu_writer_t *w, float p)
{
    return w->has_pressure ? frac_to_dev(&w->ap, p) : 0;
}

void evemu_writer_hover_f(evemu_writer_t *w, float fx, float fy)
{
    evemu_writer_hover(w, evemu_writer_dev_x(w, fx), evemu_writer_dev_y(w, fy));
}

void evemu_writer_down_f(evemu_writer_t *w, float fx, float fy, float p)
{
    evemu_writer_down(w, evemu_writer_dev_x(w, fx), evemu_writer_dev_y(w, fy),
                      evemu_writer_dev_p(w, p));
}

void evemu_writer_move_f(evemu_writer_t *w, float fx, float fy, float p)
{
    evemu_writer_move(w, evemu_writer_dev_x(w, fx), evemu_writer_dev_y(w, fy),
                      evemu_writer_dev_p(w, p));
}

void evemu_writer_stroke_f(evemu_writer_t *w, float fx0, float fy0, float fx1,
                           float fy1, int steps, float p0, float p1)
{
    if (steps < 1) steps = 1;
    evemu_writer_down_f(w, fx0, fy0, p0);
    for (int i = 1; i <= steps; i++) {
        float t = (float)i / (float)steps;
        evemu_writer_move_f(w, fx0 + (fx1 - fx0) * t, fy0 + (fy1 - fy0) * t,
                            p0 + (p1 - p0) * t);
    }
    evemu_writer_up(w);
}
