/* input_replay.c — evemu recordings replayed as a live pen; see
 * input_replay.h.
 *
 * The file is read into memory once.  libevemu parses the description (it
 * is the reference reader of the format, and the abs ranges the decoder
 * normalises with come from there); the event lines are parsed here, with
 * line numbers for the error message and the vanish marker that libevemu
 * would skip as a comment.  Depends on libevemu and pen_decode.c. */
#include "input_replay.h"

#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <evemu.h>

#define MARK_VANISH 0xffffu   /* event type of a vanish marker in the table */

typedef struct {
    uint32_t t_ms;             /* recorded time after the first event        */
    uint16_t type, code;
    int32_t value;
} tm_replay_ev_t;

struct tm_replay {
    tm_replay_ev_t *ev;
    int count, real_count, next;
    int started;
    uint32_t t0;
    uint8_t present;           /* the core has been told the device is here */
    tm_pen_decoder_t dec;
    char devname[80];
};

static void fail(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void fail(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

/* Highest code Linux defines for each event type; -1: not a type. */
static int type_max_code(unsigned type)
{
    switch (type) {
    case EV_SYN: return SYN_MAX;
    case EV_KEY: return KEY_MAX;
    case EV_REL: return REL_MAX;
    case EV_ABS: return ABS_MAX;
    case EV_MSC: return MSC_MAX;
    case EV_SW:  return SW_MAX;
    case EV_LED: return LED_MAX;
    case EV_SND: return SND_MAX;
    case EV_REP: return REP_MAX;
    case EV_FF:  return FF_MAX;
    case EV_PWR: return 0;
    case EV_FF_STATUS: return FF_STATUS_MAX;
    default: return -1;
    }
}

static const char *skip_blanks(const char *p, const char *end)
{
    while (p < end && (*p == ' ' || *p == '\t')) p++;
    return p;
}

/* Parses an unsigned number in base 10 or 16; NULL if there is none or it
 * exceeds limit. */
static const char *parse_unsigned(const char *p, const char *end, int base,
                                  uint64_t limit, uint64_t *out, int *ndigits)
{
    uint64_t v = 0;
    int n = 0;
    for (; p < end; p++, n++) {
        int d;
        if (*p >= '0' && *p <= '9') d = *p - '0';
        else if (base == 16 && *p >= 'a' && *p <= 'f') d = *p - 'a' + 10;
        else if (base == 16 && *p >= 'A' && *p <= 'F') d = *p - 'A' + 10;
        else break;
        v = v * (uint64_t)base + (uint64_t)d;
        if (v > limit) return NULL;
    }
    if (n == 0) return NULL;
    *out = v;
    if (ndigits) *ndigits = n;
    return p;
}

/* "E: <sec>.<usec> <type hex> <code hex> <value>[ # comment]".
 * Returns 0, or -1 when the line is not of that form. */
static int parse_event_line(const char *p, const char *end, uint64_t *t_us,
                            unsigned *type, unsigned *code, int32_t *value)
{
    uint64_t sec, usec, ty, co, mag;
    int nd;
    p = skip_blanks(p + 2, end);
    if (!(p = parse_unsigned(p, end, 10, (uint64_t)1 << 40, &sec, NULL))) return -1;
    if (p >= end || *p++ != '.') return -1;
    if (!(p = parse_unsigned(p, end, 10, 999999, &usec, &nd)) || nd > 6) return -1;
    for (; nd < 6; nd++) usec *= 10;   /* "0.5" means half a second */
    p = skip_blanks(p, end);
    if (!(p = parse_unsigned(p, end, 16, 0xffff, &ty, NULL))) return -1;
    p = skip_blanks(p, end);
    if (!(p = parse_unsigned(p, end, 16, 0xffff, &co, NULL))) return -1;
    p = skip_blanks(p, end);
    int neg = p < end && *p == '-';
    if (neg || (p < end && *p == '+')) p++;
    if (!(p = parse_unsigned(p, end, 10, (uint64_t)INT32_MAX + 1, &mag, NULL))) return -1;
    if (!neg && mag > INT32_MAX) return -1;
    p = skip_blanks(p, end);
    if (p < end && *p != '#' && *p != '\r') return -1;
    *t_us = sec * 1000000u + usec;
    *type = (unsigned)ty;
    *code = (unsigned)co;
    *value = neg ? (int32_t)(-(int64_t)mag) : (int32_t)mag;
    return 0;
}

static int is_description_line(const char *p, const char *end)
{
    return end - p >= 2 && p[1] == ':' && strchr("NIPBALS", p[0]) != NULL;
}

static void caps_axis(const struct evemu_device *dev, int code, tm_pen_axis_t *a)
{
    memset(a, 0, sizeof *a);
    if (!evemu_has_event(dev, EV_ABS, code)) return;
    a->present = 1;
    a->min = evemu_get_abs_minimum(dev, code);
    a->max = evemu_get_abs_maximum(dev, code);
    a->res = evemu_get_abs_resolution(dev, code);
}

/* Same judgement as the libevdev backend, from the file's description. */
static void caps_from_evemu(const struct evemu_device *dev, tm_pen_caps_t *c)
{
    memset(c, 0, sizeof *c);
    int absxy = evemu_has_event(dev, EV_ABS, ABS_X) && evemu_has_event(dev, EV_ABS, ABS_Y);
    c->use_mt = !absxy;
    caps_axis(dev, c->use_mt ? ABS_MT_POSITION_X : ABS_X, &c->x);
    caps_axis(dev, c->use_mt ? ABS_MT_POSITION_Y : ABS_Y, &c->y);
    caps_axis(dev, c->use_mt ? ABS_MT_PRESSURE : ABS_PRESSURE, &c->pressure);
    if (c->pressure.present && c->pressure.max <= c->pressure.min) c->pressure.present = 0;
    caps_axis(dev, ABS_TILT_X, &c->tilt_x);
    caps_axis(dev, ABS_TILT_Y, &c->tilt_y);
    c->has_touch = evemu_has_event(dev, EV_KEY, BTN_TOUCH);
    for (int k = BTN_TOOL_PEN; k <= BTN_TOOL_QUINTTAP; k++)
        if (evemu_has_event(dev, EV_KEY, k)) c->has_tool = 1;
    for (int k = BTN_TOOL_DOUBLETAP; k <= BTN_TOOL_QUADTAP; k++)
        if (evemu_has_event(dev, EV_KEY, k)) c->has_tool = 1;
    c->direct = evemu_has_prop(dev, INPUT_PROP_DIRECT) != 0;
    int pen = evemu_has_event(dev, EV_KEY, BTN_TOOL_PEN);
    c->default_tool = pen ? TM_DEVICE_TOOL_PEN
                    : (c->use_mt || evemu_has_event(dev, EV_KEY, BTN_TOOL_FINGER))
                      ? TM_DEVICE_TOOL_TOUCH : TM_DEVICE_TOOL_PEN;
}

/* Reads the stream to its end into one buffer (NUL-terminated). */
static char *slurp(FILE *fp, size_t *len, int *too_big)
{
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    *too_big = 0;
    if (!buf) return NULL;
    for (;;) {
        if (n == cap) {
            if (cap >= TM_REPLAY_MAX_BYTES) { *too_big = 1; free(buf); return NULL; }
            char *nb = realloc(buf, cap * 2 + 1);
            if (!nb) { free(buf); return NULL; }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, fp);
        n += got;
        if (got == 0) break;
    }
    if (ferror(fp)) { free(buf); return NULL; }
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* Parses the event lines after the description into r->ev. */
static int parse_events(tm_replay_t *r, const char *buf, size_t len, size_t start,
                        const char *name, char *err, size_t errlen)
{
    size_t lines = 1;
    for (size_t i = 0; i < len; i++) lines += buf[i] == '\n';
    if (lines > TM_REPLAY_MAX_EVENTS) lines = TM_REPLAY_MAX_EVENTS + 1;
    r->ev = malloc(lines * sizeof *r->ev);
    if (!r->ev) {
        fail(err, errlen, "%s: not enough memory to load the recording.", name);
        return -1;
    }
    int line_no = 1;
    for (size_t i = 0; i < start; i++) line_no += buf[i] == '\n';

    uint64_t base_us = 0, prev_us = 0;
    int seen_event = 0;
    const char *p = buf + start, *end = buf + len;
    for (; p < end; line_no++) {
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        const char *le = eol ? eol : end;
        const char *q = skip_blanks(p, le);
        if (q == le || *q == '\r') {
            /* blank */
        } else if (*q == '#') {
            size_t ml = strlen(TM_REPLAY_VANISH_MARKER);
            if ((size_t)(le - q) >= ml && memcmp(q, TM_REPLAY_VANISH_MARKER, ml) == 0) {
                if (r->count >= (int)TM_REPLAY_MAX_EVENTS) goto too_many;
                tm_replay_ev_t *e = &r->ev[r->count++];
                e->t_ms = seen_event ? (uint32_t)((prev_us - base_us) / 1000) : 0;
                e->type = MARK_VANISH;
                e->code = 0;
                e->value = 0;
            }
        } else if (le - q >= 2 && q[0] == 'E' && q[1] == ':') {
            uint64_t t;
            unsigned type, code;
            int32_t value;
            if (parse_event_line(q, le, &t, &type, &code, &value) < 0) {
                fail(err, errlen, "%s: line %d is not an event line of the form "
                     "\"E: seconds.microseconds type code value\".", name, line_no);
                return -1;
            }
            int maxc = type_max_code(type);
            if (maxc < 0) {
                fail(err, errlen, "%s: line %d has event type 0x%x, which Linux does "
                     "not define.", name, line_no, type);
                return -1;
            }
            if ((int)code > maxc) {
                fail(err, errlen, "%s: line %d has event code 0x%x, beyond the largest "
                     "code (0x%x) of its type.", name, line_no, code, (unsigned)maxc);
                return -1;
            }
            if (!seen_event) { base_us = prev_us = t; seen_event = 1; }
            /* a recording that steps back in time (a clock change) plays
             * the late events at once instead of being refused */
            if (t < prev_us) t = prev_us;
            prev_us = t;
            if ((t - base_us) / 1000 > UINT32_MAX) {
                fail(err, errlen, "%s: line %d is more than 49 days after the first "
                     "event; split the recording.", name, line_no);
                return -1;
            }
            if (r->count >= (int)TM_REPLAY_MAX_EVENTS) goto too_many;
            tm_replay_ev_t *e = &r->ev[r->count++];
            e->t_ms = (uint32_t)((t - base_us) / 1000);
            e->type = (uint16_t)type;
            e->code = (uint16_t)code;
            e->value = value;
            r->real_count++;
        } else if (!seen_event && is_description_line(q, le)) {
            /* libevemu leaves the stream on its last description line when
             * no event follows it */
        } else {
            fail(err, errlen, "%s: line %d is neither an event (E:) nor a comment (#); "
                 "an evemu recording has only those after its description.", name, line_no);
            return -1;
        }
        p = eol ? eol + 1 : end;
    }
    if (r->real_count == 0) {
        fail(err, errlen, "%s: has a device description but no events (E: lines); "
             "record some pen input with evemu-record.", name);
        return -1;
    }
    return 0;
too_many:
    fail(err, errlen, "%s: has more than %u events, more than a replay can hold.",
         name, (unsigned)TM_REPLAY_MAX_EVENTS);
    return -1;
}

int tm_replay_open_stream(tm_replay_t **out, FILE *fp, const char *name,
                          const tm_pen_map_t *map, char *err, size_t errlen)
{
    *out = NULL;
    if (!name) name = "recording";
    size_t len = 0;
    int too_big = 0;
    char *buf = slurp(fp, &len, &too_big);
    if (!buf) {
        if (too_big)
            fail(err, errlen, "%s: is larger than %u MiB, too large for a pen recording.",
                 name, (unsigned)(TM_REPLAY_MAX_BYTES >> 20));
        else
            fail(err, errlen, "%s: could not be read (%s).", name, strerror(errno ? errno : EIO));
        return -1;
    }
    if (len == 0) {
        fail(err, errlen, "%s: is empty; an evemu recording starts with a device "
             "description (N:, I:, B:, A: lines).", name);
        free(buf);
        return -1;
    }
    if (memchr(buf, '\0', len)) {
        fail(err, errlen, "%s: contains a NUL byte, so it is not a text evemu recording.", name);
        free(buf);
        return -1;
    }

    tm_replay_t *r = calloc(1, sizeof *r);
    struct evemu_device *dev = evemu_new(NULL);
    FILE *mf = fmemopen(buf, len, "r");
    int rc = -1;
    if (!r || !dev || !mf) {
        fail(err, errlen, "%s: not enough memory to load the recording.", name);
        goto out;
    }
    /* evemu_read leaks its line buffer on a file without any line of two
     * characters; a description always has its "N:" line */
    if (!strstr(buf, "N:") || evemu_read(dev, mf) <= 0) {
        fail(err, errlen, "%s: does not start with a valid evemu device description "
             "(N:, I:, P:, B: and A: lines, as evemu-record writes).", name);
        goto out;
    }
    long start = ftell(mf);
    if (start < 0 || (size_t)start > len) start = (long)len;
    snprintf(r->devname, sizeof r->devname, "%s", evemu_get_name(dev));

    tm_pen_caps_t caps;
    caps_from_evemu(dev, &caps);
    if (!caps.x.present || !caps.y.present) {
        fail(err, errlen, "%s: describes \"%s\", which has no ABS_X/ABS_Y or "
             "ABS_MT_POSITION axes, so it is not a pen or touch screen.", name, r->devname);
        goto out;
    }
    if (caps.x.max <= caps.x.min || caps.y.max <= caps.y.min) {
        fail(err, errlen, "%s: gives an empty range for its x or y axis (A: lines), "
             "so positions cannot be mapped to the screen.", name);
        goto out;
    }
    if (parse_events(r, buf, len, (size_t)start, name, err, errlen) < 0) goto out;

    tm_pen_map_t m;
    if (map) m = *map;
    else tm_pen_map_default(&m, 1, 1);
    tm_pen_decode_init(&r->dec, &caps, &m);
    rc = 0;
out:
    if (mf) fclose(mf);
    if (dev) evemu_delete(dev);
    free(buf);
    if (rc < 0) {
        if (r) free(r->ev);
        free(r);
        return -1;
    }
    *out = r;
    return 0;
}

int tm_replay_open(tm_replay_t **out, const char *path, const tm_pen_map_t *map,
                   char *err, size_t errlen)
{
    *out = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        fail(err, errlen, "%s: cannot be opened (%s).", path, strerror(errno));
        return -1;
    }
    int rc = tm_replay_open_stream(out, fp, path, map, err, errlen);
    fclose(fp);
    return rc;
}

static void device_event(tm_event_t *e, int added, uint32_t t)
{
    memset(e, 0, sizeof *e);
    e->type = TM_EV_DEVICE;
    e->tool = TM_DEVICE_TOOL_PEN;
    e->flags = added ? TM_EVF_ADDED : 0;
    e->time_ms = t;
}

int tm_replay_poll(tm_replay_t *r, uint32_t now_ms, tm_event_t *evs, int max)
{
    int n = 0;
    if (!r->started) {
        r->started = 1;
        r->t0 = now_ms;
    }
    uint32_t elapsed = now_ms - r->t0;
    /* room for one decoded event's output plus a DEVICE event */
    while (r->next < r->count && max - n >= TM_PEN_DECODE_MAX_OUT + 1) {
        const tm_replay_ev_t *e = &r->ev[r->next];
        if (e->t_ms > elapsed) break;
        uint32_t t = r->t0 + e->t_ms;
        r->next++;
        if (e->type == MARK_VANISH) {
            if (!r->present) continue;
            n += tm_pen_decode_cancel(&r->dec, t, evs + n, max - n);
            device_event(&evs[n++], 0, t);
            r->present = 0;
            continue;
        }
        if (!r->present) {
            device_event(&evs[n++], 1, t);
            r->present = 1;
        }
        struct input_event ie;
        memset(&ie, 0, sizeof ie);
        ie.type = e->type;
        ie.code = e->code;
        ie.value = e->value;
        n += tm_pen_decode_event(&r->dec, &ie, t, evs + n, max - n);
    }
    return n;
}

int tm_replay_done(const tm_replay_t *r)
{
    return r->next >= r->count;
}

void tm_replay_set_map(tm_replay_t *r, const tm_pen_map_t *map)
{
    tm_pen_decode_set_map(&r->dec, map);
}

int tm_replay_event_count(const tm_replay_t *r)
{
    return r->real_count;
}

uint32_t tm_replay_duration_ms(const tm_replay_t *r)
{
    return r->count ? r->ev[r->count - 1].t_ms : 0;
}

uint32_t tm_replay_next_ms(const tm_replay_t *r)
{
    return r->next < r->count ? r->ev[r->next].t_ms : UINT32_MAX;
}

const char *tm_replay_name(const tm_replay_t *r)
{
    return r->devname;
}

void tm_replay_close(tm_replay_t *r)
{
    if (!r) return;
    free(r->ev);
    free(r);
}
