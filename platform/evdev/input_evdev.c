/* input_evdev.c — the libevdev pen and touch-screen backend; see
 * input_evdev.h for behaviour and limits.
 *
 * Every device lives in a fixed slot with its libevdev context and its
 * decoder.  The read loop only calls libevdev_next_event (which reads into
 * libevdev's preallocated queue) and the decoder, so it never allocates.
 * Each poll reads the pens first, then the touch screens, whose contacts
 * are held back while a pen is near (touch_filter, touch_cut).
 * Depends on libevdev, inotify, and pen_decode.c. */
#include "input_evdev.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/inotify.h>
#include <time.h>
#include <unistd.h>
#include <libevdev/libevdev.h>

#define TM_EVDEV_DIR_MAX 256
#define TM_EVDEV_NAME_MAX 64

enum { SLOT_FREE = 0, SLOT_OPEN, SLOT_GONE /* closed, node name kept for replug */ };

typedef struct {
    int state;
    int fd;
    struct libevdev *dev;
    tm_pen_decoder_t dec;
    uint8_t syncing;           /* between SYN_DROPPED and the resync's -EAGAIN */
    uint8_t announce_added;    /* DEVICE (added) not yet delivered            */
    uint8_t announce_removed;  /* DEVICE (removed) not yet delivered          */
    uint8_t announced;         /* the core knows about this device            */
    uint8_t tool;              /* tm_device_tool_t of the device              */
    uint8_t muted;             /* touch: this contact's events are swallowed  */
    char node[TM_EVDEV_NAME_MAX];  /* "event5" when opened from the folder   */
    char label[TM_EVDEV_NAME_MAX];
} tm_evdev_slot_t;

struct tm_evdev {
    tm_evdev_slot_t slot[TM_MAX_INPUT_DEVICES];
    char dir[TM_EVDEV_DIR_MAX];
    int inotify_fd;
    tm_pen_map_t map;
    unsigned resyncs;
    int next_first;            /* round-robin start, so one busy pen cannot starve another */
    uint32_t pen_near_ms;      /* when a pen was last seen near the screen    */
    uint8_t pen_seen, pen_near;  /* a pen has been near; one is near now      */
    /* inotify records are read into this buffer, never the heap */
    _Alignas(struct inotify_event) char ibuf[4096];
};

/* libevdev logs every SYN_DROPPED at "info" level on stderr; a flood of
 * them is normal on a busy pen, so only errors are shown. */
static void log_errors_only(const struct libevdev *dev,
                            enum libevdev_log_priority priority, void *data,
                            const char *file, int line, const char *func,
                            const char *format, va_list args)
{
    (void)dev; (void)data; (void)file; (void)line; (void)func;
    if (priority > LIBEVDEV_LOG_ERROR) return;
    fputs("tracemove: libevdev: ", stderr);
    vfprintf(stderr, format, args);
}

static int has_any_tool(const struct libevdev *dev)
{
    for (unsigned c = BTN_TOOL_PEN; c <= BTN_TOOL_QUINTTAP; c++)
        if (libevdev_has_event_code(dev, EV_KEY, c)) return 1;
    for (unsigned c = BTN_TOOL_DOUBLETAP; c <= BTN_TOOL_QUADTAP; c++)
        if (libevdev_has_event_code(dev, EV_KEY, c)) return 1;
    return 0;
}

/* Pen, touch screen, or something we leave alone (-1).  Judged by what the
 * device can report, never by its name. */
static int classify(const struct libevdev *dev)
{
    int direct = libevdev_has_property(dev, INPUT_PROP_DIRECT);
    int absxy = libevdev_has_event_code(dev, EV_ABS, ABS_X) &&
                libevdev_has_event_code(dev, EV_ABS, ABS_Y);
    int mtxy = libevdev_has_event_code(dev, EV_ABS, ABS_MT_POSITION_X) &&
               libevdev_has_event_code(dev, EV_ABS, ABS_MT_POSITION_Y);
    int touch = libevdev_has_event_code(dev, EV_KEY, BTN_TOUCH);
    if (absxy && libevdev_has_event_code(dev, EV_KEY, BTN_TOOL_PEN))
        return TM_DEVICE_TOOL_PEN;
    if (direct && (mtxy || (absxy && touch))) {
        /* a direct device with finger bits or slots is a touch screen; one
         * with only BTN_TOUCH is a resistive pen display */
        if (mtxy || libevdev_has_event_code(dev, EV_KEY, BTN_TOOL_FINGER))
            return TM_DEVICE_TOOL_TOUCH;
        return TM_DEVICE_TOOL_PEN;
    }
    return -1;
}

static void caps_axis(const struct libevdev *dev, unsigned code, tm_pen_axis_t *a)
{
    memset(a, 0, sizeof *a);
    const struct input_absinfo *ai = libevdev_get_abs_info(dev, code);
    if (!ai) return;
    a->present = 1;
    a->min = ai->minimum;
    a->max = ai->maximum;
    a->res = ai->resolution;
}

static void caps_from_device(const struct libevdev *dev, int tool, tm_pen_caps_t *c)
{
    memset(c, 0, sizeof *c);
    int absxy = libevdev_has_event_code(dev, EV_ABS, ABS_X) &&
                libevdev_has_event_code(dev, EV_ABS, ABS_Y);
    c->use_mt = !absxy;
    caps_axis(dev, c->use_mt ? ABS_MT_POSITION_X : ABS_X, &c->x);
    caps_axis(dev, c->use_mt ? ABS_MT_POSITION_Y : ABS_Y, &c->y);
    caps_axis(dev, c->use_mt ? ABS_MT_PRESSURE : ABS_PRESSURE, &c->pressure);
    if (c->pressure.present && c->pressure.max <= c->pressure.min)
        c->pressure.present = 0;   /* a constant "pressure" measures nothing */
    caps_axis(dev, ABS_TILT_X, &c->tilt_x);
    caps_axis(dev, ABS_TILT_Y, &c->tilt_y);
    c->has_touch = libevdev_has_event_code(dev, EV_KEY, BTN_TOUCH);
    c->has_tool = has_any_tool(dev);
    c->direct = libevdev_has_property(dev, INPUT_PROP_DIRECT);
    c->default_tool = (uint8_t)tool;
    if (c->use_mt) {
        c->major_code = libevdev_has_event_code(dev, EV_ABS, ABS_MT_TOUCH_MAJOR) ? ABS_MT_TOUCH_MAJOR
                      : libevdev_has_event_code(dev, EV_ABS, ABS_MT_WIDTH_MAJOR) ? ABS_MT_WIDTH_MAJOR : 0;
        if (c->major_code) caps_axis(dev, c->major_code, &c->major);
    }
}

/* The device may already be in proximity or touching when we open it. */
static void seed_state(tm_evdev_slot_t *s)
{
    static const unsigned abs_codes[] = { ABS_X, ABS_Y, ABS_PRESSURE, ABS_TILT_X, ABS_TILT_Y };
    static const unsigned key_codes[] = {
        BTN_TOUCH, BTN_STYLUS, BTN_STYLUS2, BTN_TOOL_PEN, BTN_TOOL_RUBBER,
        BTN_TOOL_BRUSH, BTN_TOOL_PENCIL, BTN_TOOL_AIRBRUSH, BTN_TOOL_FINGER,
        BTN_TOOL_MOUSE, BTN_TOOL_LENS };
    for (size_t i = 0; i < sizeof abs_codes / sizeof abs_codes[0]; i++)
        if (libevdev_has_event_code(s->dev, EV_ABS, abs_codes[i]))
            tm_pen_decode_seed(&s->dec, EV_ABS, abs_codes[i],
                               libevdev_get_event_value(s->dev, EV_ABS, abs_codes[i]));
    for (size_t i = 0; i < sizeof key_codes / sizeof key_codes[0]; i++)
        if (libevdev_has_event_code(s->dev, EV_KEY, key_codes[i]))
            tm_pen_decode_seed(&s->dec, EV_KEY, key_codes[i],
                               libevdev_get_event_value(s->dev, EV_KEY, key_codes[i]));
    if (s->dec.caps.use_mt && libevdev_get_num_slots(s->dev) > 0) {
        int n = libevdev_get_num_slots(s->dev);
        for (int k = 0; k < n; k++) {
            if (libevdev_get_slot_value(s->dev, (unsigned)k, ABS_MT_TRACKING_ID) < 0) continue;
            tm_pen_decode_seed(&s->dec, EV_ABS, ABS_MT_SLOT, k);
            tm_pen_decode_seed(&s->dec, EV_ABS, ABS_MT_TRACKING_ID,
                               libevdev_get_slot_value(s->dev, (unsigned)k, ABS_MT_TRACKING_ID));
            tm_pen_decode_seed(&s->dec, EV_ABS, ABS_MT_POSITION_X,
                               libevdev_get_slot_value(s->dev, (unsigned)k, ABS_MT_POSITION_X));
            tm_pen_decode_seed(&s->dec, EV_ABS, ABS_MT_POSITION_Y,
                               libevdev_get_slot_value(s->dev, (unsigned)k, ABS_MT_POSITION_Y));
            break;
        }
        tm_pen_decode_seed(&s->dec, EV_ABS, ABS_MT_SLOT, libevdev_get_current_slot(s->dev));
    }
}

static tm_evdev_slot_t *slot_find_node(tm_evdev_t *in, const char *node, int state)
{
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++)
        if (in->slot[i].state == state && strcmp(in->slot[i].node, node) == 0)
            return &in->slot[i];
    return NULL;
}

/* A slot for a new device: the one this node had before (so the core sees
 * the same slot come back), else a free one, else one whose device left
 * and has been reported gone. */
static tm_evdev_slot_t *slot_pick(tm_evdev_t *in, const char *node)
{
    if (node) {
        tm_evdev_slot_t *s = slot_find_node(in, node, SLOT_GONE);
        if (s && !s->announce_removed) return s;
    }
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++)
        if (in->slot[i].state == SLOT_FREE) return &in->slot[i];
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++)
        if (in->slot[i].state == SLOT_GONE && !in->slot[i].announce_removed)
            return &in->slot[i];
    return NULL;
}

/* Allocates: libevdev's context. */
static int slot_adopt(tm_evdev_t *in, int fd, const char *label, const char *node)
{
    tm_evdev_slot_t *s = slot_pick(in, node);
    if (!s) return -ENOSPC;
    struct libevdev *dev = libevdev_new();
    if (!dev) return -ENOMEM;
    libevdev_set_device_log_function(dev, log_errors_only, LIBEVDEV_LOG_ERROR, NULL);
    int rc = libevdev_set_fd(dev, fd);
    if (rc < 0) { libevdev_free(dev); return rc; }
    int tool = classify(dev);
    if (tool < 0) { libevdev_free(dev); return -ENOTSUP; }
    /* kernel timestamps on the same clock as tm_clock_ms (a device that
     * refuses keeps wall-clock stamps; poll then falls back to now) */
    (void)libevdev_set_clock_id(dev, CLOCK_MONOTONIC);

    memset(s, 0, sizeof *s);
    s->state = SLOT_OPEN;
    s->fd = fd;
    s->dev = dev;
    s->tool = (uint8_t)tool;
    s->announce_added = 1;
    snprintf(s->node, sizeof s->node, "%s", node ? node : "");
    snprintf(s->label, sizeof s->label, "%s",
             label && *label ? label : libevdev_get_name(dev));
    tm_pen_caps_t caps;
    caps_from_device(dev, tool, &caps);
    tm_pen_decode_init(&s->dec, &caps, &in->map);
    seed_state(s);
    return (int)(s - in->slot);
}

/* Opens a node of the folder if it is a pen we do not have open yet.
 * EACCES is normal right after IN_CREATE: udev has not set the mode yet;
 * the IN_ATTRIB that follows retries. */
static void node_try_open(tm_evdev_t *in, const char *node)
{
    if (strncmp(node, "event", 5) != 0) return;
    if (slot_find_node(in, node, SLOT_OPEN)) return;
    char path[TM_EVDEV_DIR_MAX + TM_EVDEV_NAME_MAX + 2];
    snprintf(path, sizeof path, "%s/%s", in->dir, node);
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return;
    if (slot_adopt(in, fd, NULL, node) < 0) close(fd);
}

static void dir_scan(tm_evdev_t *in)
{
    DIR *d = opendir(in->dir);
    if (!d) return;
    struct dirent *de;
    while ((de = readdir(d)) != NULL)
        if (strlen(de->d_name) < TM_EVDEV_NAME_MAX) node_try_open(in, de->d_name);
    closedir(d);
}

static void watch_drain(tm_evdev_t *in)
{
    if (in->inotify_fd < 0) return;
    for (;;) {
        ssize_t len = read(in->inotify_fd, in->ibuf, sizeof in->ibuf);
        if (len <= 0) return;   /* EAGAIN: nothing more */
        for (ssize_t off = 0; off + (ssize_t)sizeof(struct inotify_event) <= len;) {
            const struct inotify_event *ie = (const struct inotify_event *)(in->ibuf + off);
            if (ie->mask & IN_Q_OVERFLOW)
                dir_scan(in);   /* we missed some: look at everything */
            else if (ie->len > 0 && strnlen(ie->name, ie->len) < TM_EVDEV_NAME_MAX)
                node_try_open(in, ie->name);
            off += (ssize_t)sizeof(struct inotify_event) + ie->len;
        }
    }
}

static int announce(tm_evdev_slot_t *s, int index, uint32_t now_ms, tm_event_t *evs, int max)
{
    int n = 0;
    if (s->announce_removed && n < max) {
        memset(&evs[n], 0, sizeof evs[n]);
        evs[n].type = TM_EV_DEVICE;
        evs[n].tool = s->tool;
        evs[n].device = index;
        evs[n].time_ms = now_ms;
        n++;
        s->announce_removed = 0;
        s->announced = 0;
        if (s->state == SLOT_GONE && !s->node[0]) s->state = SLOT_FREE;
    }
    if (s->announce_added && !s->announce_removed && n < max) {
        memset(&evs[n], 0, sizeof evs[n]);
        evs[n].type = TM_EV_DEVICE;
        evs[n].tool = s->tool;
        evs[n].flags = TM_EVF_ADDED;
        evs[n].device = index;
        evs[n].time_ms = now_ms;
        n++;
        s->announce_added = 0;
        s->announced = 1;
    }
    return n;
}

/* The device is gone: end the stroke, close, tell the core, and look for
 * the node again at once (a fast replug may already have recreated it). */
static int slot_lose(tm_evdev_t *in, tm_evdev_slot_t *s, uint32_t now_ms,
                     tm_event_t *evs, int max)
{
    int n = tm_pen_decode_cancel(&s->dec, now_ms, evs, max);
    libevdev_free(s->dev);
    close(s->fd);
    s->dev = NULL;
    s->fd = -1;
    s->syncing = 0;
    s->state = SLOT_GONE;
    if (s->announce_added) s->announce_added = 0;   /* never told: say nothing */
    else s->announce_removed = 1;
    n += announce(s, (int)(s - in->slot), now_ms, evs + n, max - n);
    if (s->node[0]) {
        char node[TM_EVDEV_NAME_MAX];
        memcpy(node, s->node, sizeof node);
        node_try_open(in, node);
    } else if (!s->announce_removed) {
        s->state = SLOT_FREE;
    }
    return n;
}

static uint32_t event_time_ms(const struct input_event *ev, uint32_t now_ms, int64_t mono_us)
{
    int64_t t = (int64_t)ev->input_event_sec * 1000000 + ev->input_event_usec;
    int64_t age = mono_us - t;
    /* not on our clock (or absurd): the event is "now" */
    if (age < 0 || age > 10 * 1000000) return now_ms;
    return now_ms - (uint32_t)(age / 1000);
}

static int slot_read(tm_evdev_t *in, tm_evdev_slot_t *s, uint32_t now_ms,
                     int64_t mono_us, tm_event_t *evs, int max)
{
    int n = 0;
    /* keep room for what one event can produce, or for cancel + removed */
    while (max - n >= TM_PEN_DECODE_MAX_OUT + 1) {
        struct input_event ev;
        int rc = libevdev_next_event(s->dev, s->syncing ? LIBEVDEV_READ_FLAG_SYNC
                                                        : LIBEVDEV_READ_FLAG_NORMAL, &ev);
        if (rc == LIBEVDEV_READ_STATUS_SYNC) {
            if (!s->syncing) {
                /* ev is the SYN_DROPPED itself; the events that follow in
                 * sync mode bring us to the device's true state */
                s->syncing = 1;
                in->resyncs++;
                s->dec.dropped++;
                continue;
            }
            n += tm_pen_decode_event(&s->dec, &ev, event_time_ms(&ev, now_ms, mono_us),
                                     evs + n, max - n);
            continue;
        }
        if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
            n += tm_pen_decode_event(&s->dec, &ev, event_time_ms(&ev, now_ms, mono_us),
                                     evs + n, max - n);
            continue;
        }
        if (rc == -EAGAIN) {
            if (s->syncing) { s->syncing = 0; continue; }  /* resync done */
            break;
        }
        if (rc == -EINTR) break;
        /* -ENODEV (unplugged) or any other read error: the device is lost */
        n += slot_lose(in, s, now_ms, evs + n, max - n);
        break;
    }
    return n;
}

int tm_evdev_open(tm_evdev_t **out, const tm_evdev_config_t *cfg)
{
    *out = NULL;
    tm_evdev_t *in = calloc(1, sizeof *in);
    if (!in) return -1;
    in->inotify_fd = -1;
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++) in->slot[i].fd = -1;
    in->map = cfg->map;
    if (cfg->dir && *cfg->dir) {
        snprintf(in->dir, sizeof in->dir, "%s", cfg->dir);
        /* watch first, scan second: a device appearing in between is seen
         * twice (harmless) rather than not at all */
        in->inotify_fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
        if (in->inotify_fd >= 0 &&
            inotify_add_watch(in->inotify_fd, in->dir, IN_CREATE | IN_ATTRIB | IN_MOVED_TO) < 0) {
            close(in->inotify_fd);
            in->inotify_fd = -1;   /* no folder (no /dev/input here): no hotplug */
        }
        dir_scan(in);
    }
    *out = in;
    return 0;
}

int tm_evdev_add_fd(tm_evdev_t *in, int fd, const char *label)
{
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0) return -errno;
    if (!(fl & O_NONBLOCK) && fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0) return -errno;
    return slot_adopt(in, fd, label, NULL);
}

static int pen_hold(const tm_evdev_t *in, uint32_t now_ms)
{
    return in->pen_near || (in->pen_seen && now_ms - in->pen_near_ms < TM_EVDEV_PEN_HOLD_MS);
}

/* Touches while a pen is near (and TM_EVDEV_PEN_HOLD_MS after) do not
 * reach the core: the hand holding the pen rests on the screen.  A contact
 * that began before the pen came ends there (a cancelled PEN_UP), and the
 * rest of it is swallowed.  Filters evs[0..n) of one touch slot in place. */
static int touch_filter(tm_evdev_t *in, tm_evdev_slot_t *s, uint32_t now_ms, tm_event_t *evs, int n)
{
    int hold = pen_hold(in, now_ms);
    int k = 0;
    for (int i = 0; i < n; i++) {
        tm_event_t e = evs[i];
        if (e.type == TM_EV_DEVICE) { evs[k++] = e; continue; }
        if (s->muted) {
            if (e.type == TM_EV_PEN_UP) s->muted = 0;
            continue;
        }
        if (hold) {
            if (e.type == TM_EV_PEN_DOWN) { s->muted = 1; continue; }
            if (e.type == TM_EV_PEN_MOVE) {
                e.type = TM_EV_PEN_UP;
                e.flags |= TM_EVF_CANCELLED;
                e.pressure = 0.0f;
                s->muted = 1;
            } else if (e.type != TM_EV_PEN_UP) continue;
        }
        evs[k++] = e;
    }
    return k;
}

/* The pen came near while a finger draws: the finger's stroke ends before
 * the pen's events (a cancelled PEN_UP put in front of evs[0..n)). */
static int touch_cut(tm_evdev_t *in, uint32_t now_ms, tm_event_t *evs, int n, int max)
{
    for (int i = 0; i < TM_MAX_INPUT_DEVICES && n < max; i++) {
        tm_evdev_slot_t *s = &in->slot[i];
        if (s->state != SLOT_OPEN || s->tool != TM_DEVICE_TOOL_TOUCH || !s->dec.down || s->muted) continue;
        memmove(evs + 1, evs, (size_t)n * sizeof *evs);
        evs[0] = s->dec.last;
        evs[0].type = TM_EV_PEN_UP;
        evs[0].flags |= TM_EVF_CANCELLED;
        evs[0].pressure = 0.0f;
        evs[0].time_ms = now_ms;
        s->muted = 1;
        n++;
    }
    return n;
}

/* Pens first, so a touch read in the same poll knows whether one is near. */
int tm_evdev_poll(tm_evdev_t *in, uint32_t now_ms, tm_event_t *evs, int max)
{
    int n = 0;
    watch_drain(in);
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    int64_t mono_us = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
    in->pen_near = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1 && pen_hold(in, now_ms)) n = touch_cut(in, now_ms, evs, n, max);
        for (int k = 0; k < TM_MAX_INPUT_DEVICES; k++) {
            int i = (in->next_first + k) % TM_MAX_INPUT_DEVICES;
            tm_evdev_slot_t *s = &in->slot[i];
            int touch = s->tool == TM_DEVICE_TOOL_TOUCH;
            if (touch != pass) continue;
            int first = n;
            n += announce(s, i, now_ms, evs + n, max - n);
            if (s->state == SLOT_OPEN && !s->announce_added)
                n += slot_read(in, s, now_ms, mono_us, evs + n, max - n);
            if (touch) {
                n = first + touch_filter(in, s, now_ms, evs + first, n - first);
                continue;
            }
            for (int e = first; e < n; e++)
                if (evs[e].type != TM_EV_DEVICE) { in->pen_near_ms = now_ms; in->pen_seen = 1; }
            if (s->state == SLOT_OPEN && tm_pen_decode_pen_near(&s->dec)) {
                in->pen_near = 1;
                in->pen_near_ms = now_ms;
                in->pen_seen = 1;
            }
        }
    }
    in->next_first = (in->next_first + 1) % TM_MAX_INPUT_DEVICES;
    return n;
}

int tm_evdev_fds(const tm_evdev_t *in, int *fds, int max)
{
    int n = 0;
    if (in->inotify_fd >= 0 && n < max) fds[n++] = in->inotify_fd;
    for (int i = 0; i < TM_MAX_INPUT_DEVICES && n < max; i++)
        if (in->slot[i].state == SLOT_OPEN) fds[n++] = in->slot[i].fd;
    return n;
}

void tm_evdev_set_map(tm_evdev_t *in, const tm_pen_map_t *map)
{
    in->map = *map;
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++)
        if (in->slot[i].state == SLOT_OPEN) tm_pen_decode_set_map(&in->slot[i].dec, map);
}

int tm_evdev_count(const tm_evdev_t *in)
{
    int n = 0;
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++) n += in->slot[i].state == SLOT_OPEN;
    return n;
}

const char *tm_evdev_name(const tm_evdev_t *in, int slot)
{
    if (slot < 0 || slot >= TM_MAX_INPUT_DEVICES || in->slot[slot].state != SLOT_OPEN)
        return NULL;
    return in->slot[slot].label;
}

unsigned tm_evdev_resyncs(const tm_evdev_t *in)
{
    return in->resyncs;
}

void tm_evdev_close(tm_evdev_t *in)
{
    if (!in) return;
    for (int i = 0; i < TM_MAX_INPUT_DEVICES; i++) {
        tm_evdev_slot_t *s = &in->slot[i];
        if (s->state != SLOT_OPEN) continue;
        libevdev_free(s->dev);
        close(s->fd);
    }
    if (in->inotify_fd >= 0) close(in->inotify_fd);
    free(in);
}
