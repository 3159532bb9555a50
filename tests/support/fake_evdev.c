/* fake_evdev.c — emulated evdev devices behind the real libevdev; see
 * fake_evdev.h.
 *
 * The program-wide ioctl() and read() defined here identify a fake by the
 * inode of the fd's pipe or FIFO (so dup'd fds and nodes opened by path all
 * work), answer from the fake's state, and pass everything else to the
 * kernel with syscall().  The fake's own pipe traffic uses syscall() too. */
#undef _FORTIFY_SOURCE
#include "fake_evdev.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>
#include <evemu.h>
#include "replay/input_replay.h"

#define FAKE_MAX 32
#define FAKE_MT_SLOTS 16
/* the MT axes libevdev resyncs (its ABS_MT_MIN..ABS_MT_MAX) */
#define FAKE_MT_FIRST ABS_MT_SLOT
#define FAKE_MT_LAST ABS_MT_TOOL_Y
#define FAKE_PACKET 64
#define NLONGS(bits) (((bits) + 8 * sizeof(long) - 1) / (8 * sizeof(long)))

typedef struct {
    uint64_t t_us;             /* after the recording's first event */
    uint16_t type, code;       /* type 0xffff: vanish marker         */
    int32_t value;
} fake_rec_ev_t;

struct fake_evdev {
    char name[128];
    char phys[64];
    struct input_id id;
    /* capabilities */
    unsigned long evbits[NLONGS(EV_CNT)], keybits[NLONGS(KEY_CNT)],
        relbits[NLONGS(REL_CNT)], absbits[NLONGS(ABS_CNT)], mscbits[NLONGS(MSC_CNT)],
        ledbits[NLONGS(LED_CNT)], sndbits[NLONGS(SND_CNT)], ffbits[NLONGS(FF_CNT)],
        swbits[NLONGS(SW_CNT)], propbits[NLONGS(INPUT_PROP_CNT)];
    struct input_absinfo abs_desc[ABS_CNT];   /* as described, for replug */
    /* current state, as the kernel would report it */
    struct input_absinfo abs[ABS_CNT];
    unsigned long keys[NLONGS(KEY_CNT)], leds[NLONGS(LED_CNT)],
        snds[NLONGS(SND_CNT)], sws[NLONGS(SW_CNT)];
    int mt[FAKE_MT_SLOTS][FAKE_MT_LAST - FAKE_MT_FIRST + 1];
    int nslots;
    unsigned int rep[2];
    clockid_t clock;
    /* the buffer */
    int rfd, wfd;
    dev_t st_dev;
    ino_t st_ino;
    int pipe_bytes;
    struct input_event packet[FAKE_PACKET];
    int npacket;
    int vanished;
    long overflows, discarded;
    /* the loaded recording */
    fake_rec_ev_t *rec;
    int nrec, rec_next;
    char rec_path[512];
};

static fake_evdev_t *g_fakes[FAKE_MAX];
static int g_nfakes;

/* Buffers of vanished devices that were replugged since: an fd a reader
 * still holds on one answers ENODEV, as a dead evdev client does in the
 * kernel (without this it would read EOF forever and look idle). */
#define FAKE_DEAD 64
static struct { dev_t dev; ino_t ino; } g_dead[FAKE_DEAD];
static int g_ndead, g_dead_next;

static int bit_get(const unsigned long *a, unsigned bit)
{
    return (int)((a[bit / (8 * sizeof(long))] >> (bit % (8 * sizeof(long)))) & 1ul);
}

static void bit_put(unsigned long *a, unsigned bit, int on)
{
    unsigned long m = 1ul << (bit % (8 * sizeof(long)));
    if (on) a[bit / (8 * sizeof(long))] |= m;
    else a[bit / (8 * sizeof(long))] &= ~m;
}

/* Capability bits and their size for a type; NULL for none. */
static unsigned long *type_bits(fake_evdev_t *f, unsigned type, unsigned *cnt)
{
    switch (type) {
    case 0:      *cnt = EV_CNT; return f->evbits;   /* EVIOCGBIT(0): the types */
    case EV_KEY: *cnt = KEY_CNT; return f->keybits;
    case EV_REL: *cnt = REL_CNT; return f->relbits;
    case EV_ABS: *cnt = ABS_CNT; return f->absbits;
    case EV_MSC: *cnt = MSC_CNT; return f->mscbits;
    case EV_LED: *cnt = LED_CNT; return f->ledbits;
    case EV_SND: *cnt = SND_CNT; return f->sndbits;
    case EV_FF:  *cnt = FF_CNT; return f->ffbits;
    case EV_SW:  *cnt = SW_CNT; return f->swbits;
    default:     *cnt = 0; return NULL;
    }
}

static int has_code(fake_evdev_t *f, unsigned type, unsigned code)
{
    if (type == EV_SYN) return 1;
    unsigned cnt;
    unsigned long *b = type_bits(f, type, &cnt);
    if (!b || !bit_get(f->evbits, type) || code >= cnt) return 0;
    return bit_get(b, code);
}

static void state_reset(fake_evdev_t *f)
{
    memcpy(f->abs, f->abs_desc, sizeof f->abs);
    memset(f->keys, 0, sizeof f->keys);
    memset(f->leds, 0, sizeof f->leds);
    memset(f->snds, 0, sizeof f->snds);
    memset(f->sws, 0, sizeof f->sws);
    memset(f->mt, 0, sizeof f->mt);
    for (int s = 0; s < FAKE_MT_SLOTS; s++)
        f->mt[s][ABS_MT_TRACKING_ID - FAKE_MT_FIRST] = -1;   /* no touch in any slot */
    f->npacket = 0;
    f->clock = CLOCK_REALTIME;   /* the kernel's default for a new client */
}

/* ---- the buffer --------------------------------------------------------- */
static void buffer_close(fake_evdev_t *f)
{
    if (f->wfd >= 0 && f->wfd != f->rfd) close(f->wfd);
    if (f->rfd >= 0) close(f->rfd);
    f->rfd = f->wfd = -1;
}

static int buffer_identify(fake_evdev_t *f)
{
    struct stat st;
    if (fstat(f->rfd, &st) != 0) return -1;
    f->st_dev = st.st_dev;
    f->st_ino = st.st_ino;
    if (f->pipe_bytes > 0) (void)fcntl(f->wfd, F_SETPIPE_SZ, f->pipe_bytes);
    return 0;
}

static int buffer_pipe(fake_evdev_t *f)
{
    int p[2];
    if (pipe2(p, O_NONBLOCK | O_CLOEXEC) != 0) return -1;
    f->rfd = p[0];
    f->wfd = p[1];
    return buffer_identify(f);
}

static int buffer_fifo(fake_evdev_t *f, const char *path)
{
    if (mkfifo(path, 0600) != 0) return -1;
    /* our own reader first, so that opening the writer cannot fail */
    f->rfd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (f->rfd < 0) return -1;
    f->wfd = open(path, O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (f->wfd < 0) { close(f->rfd); f->rfd = -1; return -1; }
    return buffer_identify(f);
}

static void stamp(fake_evdev_t *f, struct input_event *ev)
{
    struct timespec ts;
    clock_gettime(f->clock, &ts);
    ev->input_event_sec = ts.tv_sec;
    ev->input_event_usec = ts.tv_nsec / 1000;
}

/* One event into the client buffer; on overflow do what evdev_pass_event
 * does: throw the buffer away and queue SYN_DROPPED before the new event. */
static void buffer_put(fake_evdev_t *f, const struct input_event *ev)
{
    if (syscall(SYS_write, f->wfd, ev, sizeof *ev) == (long)sizeof *ev) return;
    if (errno != EAGAIN) return;
    f->overflows++;
    char scratch[4096];
    long got;
    while ((got = syscall(SYS_read, f->rfd, scratch, sizeof scratch)) > 0)
        f->discarded += got / (long)sizeof *ev;
    struct input_event drop = *ev;
    drop.type = EV_SYN;
    drop.code = SYN_DROPPED;
    drop.value = 0;
    (void)syscall(SYS_write, f->wfd, &drop, sizeof drop);
    (void)syscall(SYS_write, f->wfd, ev, sizeof *ev);
}

/* Delivers the frame gathered so far, ending it with a SYN_REPORT. */
static void packet_flush(fake_evdev_t *f)
{
    struct input_event syn;
    memset(&syn, 0, sizeof syn);
    syn.type = EV_SYN;
    syn.code = SYN_REPORT;
    stamp(f, &syn);
    for (int i = 0; i < f->npacket; i++) {
        f->packet[i].time = syn.time;
        buffer_put(f, &f->packet[i]);
    }
    buffer_put(f, &syn);
    f->npacket = 0;
}

/* The input core's filter: returns 1 when the event changes something (or
 * is of a kind that always passes) and updates the state. */
static int state_apply(fake_evdev_t *f, const struct input_event *ev)
{
    unsigned c = ev->code;
    int v = ev->value;
    if (!has_code(f, ev->type, c)) return 0;
    switch (ev->type) {
    case EV_KEY:
        if (v == 2) return bit_get(f->keys, c);   /* autorepeat of a held key */
        if (bit_get(f->keys, c) == (v != 0)) return 0;
        bit_put(f->keys, c, v != 0);
        return 1;
    case EV_LED: if (bit_get(f->leds, c) == (v != 0)) return 0; bit_put(f->leds, c, v != 0); return 1;
    case EV_SND: if (bit_get(f->snds, c) == (v != 0)) return 0; bit_put(f->snds, c, v != 0); return 1;
    case EV_SW:  if (bit_get(f->sws, c) == (v != 0)) return 0; bit_put(f->sws, c, v != 0); return 1;
    case EV_ABS:
        if (c == ABS_MT_SLOT) {
            if (v < 0 || v >= f->nslots) return 0;
            if (f->abs[c].value == v) return 0;
            f->abs[c].value = v;
            return 1;
        }
        if (c >= FAKE_MT_FIRST && c <= FAKE_MT_LAST && f->nslots > 0) {
            int *slotv = &f->mt[f->abs[ABS_MT_SLOT].value][c - FAKE_MT_FIRST];
            if (*slotv == v) return 0;
            *slotv = v;
            return 1;
        }
        if (f->abs[c].value == v) return 0;
        f->abs[c].value = v;
        return 1;
    default:
        return 1;   /* EV_MSC, EV_REL, ...: always passed on */
    }
}

int fake_evdev_write(fake_evdev_t *f, const struct input_event *evs, int n)
{
    if (f->vanished) { errno = ENODEV; return -1; }
    for (int i = 0; i < n; i++) {
        const struct input_event *ev = &evs[i];
        if (ev->type == EV_SYN) {
            if (ev->code == SYN_REPORT) {
                if (f->npacket > 0) packet_flush(f);   /* an empty frame is not sent */
            } else if (ev->code == SYN_DROPPED) {
                /* a recorded drop: the reader lost what was queued */
                struct input_event drop = *ev;
                stamp(f, &drop);
                buffer_put(f, &drop);
            }
            continue;
        }
        if (!state_apply(f, ev)) continue;
        f->packet[f->npacket++] = *ev;
        /* the input core ends an over-long frame itself */
        if (f->npacket == FAKE_PACKET) packet_flush(f);
    }
    return n;
}

int fake_evdev_emit(fake_evdev_t *f, unsigned type, unsigned code, int value)
{
    struct input_event ev;
    memset(&ev, 0, sizeof ev);
    ev.type = (uint16_t)type;
    ev.code = (uint16_t)code;
    ev.value = value;
    return fake_evdev_write(f, &ev, 1) < 0 ? -1 : 0;
}

/* ---- creation ------------------------------------------------------------ */
static fake_evdev_t *fake_from_evemu(const struct evemu_device *dev)
{
    if (g_nfakes >= FAKE_MAX) return NULL;
    fake_evdev_t *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    f->rfd = f->wfd = -1;
    f->pipe_bytes = 4096;
    snprintf(f->name, sizeof f->name, "%s", evemu_get_name(dev));
    snprintf(f->phys, sizeof f->phys, "fake-evdev/input%d", g_nfakes);
    f->id.bustype = (uint16_t)evemu_get_id_bustype(dev);
    f->id.vendor = (uint16_t)evemu_get_id_vendor(dev);
    f->id.product = (uint16_t)evemu_get_id_product(dev);
    f->id.version = (uint16_t)evemu_get_id_version(dev);
    for (unsigned p = 0; p < INPUT_PROP_CNT; p++)
        if (evemu_has_prop(dev, (int)p)) bit_put(f->propbits, p, 1);
    bit_put(f->evbits, EV_SYN, 1);
    for (unsigned type = 1; type < EV_CNT; type++) {
        unsigned cnt;
        unsigned long *b = type_bits(f, type, &cnt);
        if (!b) continue;
        for (unsigned c = 0; c < cnt; c++)
            if (evemu_has_event(dev, (int)type, (int)c)) {
                bit_put(b, c, 1);
                bit_put(f->evbits, type, 1);
            }
    }
    for (unsigned c = 0; c < ABS_CNT; c++) {
        if (!bit_get(f->absbits, c)) continue;
        f->abs_desc[c].minimum = evemu_get_abs_minimum(dev, (int)c);
        f->abs_desc[c].maximum = evemu_get_abs_maximum(dev, (int)c);
        f->abs_desc[c].fuzz = evemu_get_abs_fuzz(dev, (int)c);
        f->abs_desc[c].flat = evemu_get_abs_flat(dev, (int)c);
        f->abs_desc[c].resolution = evemu_get_abs_resolution(dev, (int)c);
    }
    if (bit_get(f->absbits, ABS_MT_SLOT)) {
        int n = f->abs_desc[ABS_MT_SLOT].maximum + 1;
        f->nslots = n < 1 ? 1 : n > FAKE_MT_SLOTS ? FAKE_MT_SLOTS : n;
    }
    f->rep[0] = 250;
    f->rep[1] = 33;
    state_reset(f);
    if (buffer_pipe(f) != 0) { free(f); return NULL; }
    g_fakes[g_nfakes++] = f;
    return f;
}

static fake_evdev_t *fake_from_stream(FILE *fp)
{
    struct evemu_device *dev = evemu_new(NULL);
    if (!dev) return NULL;
    fake_evdev_t *f = NULL;
    if (evemu_read(dev, fp) > 0) f = fake_from_evemu(dev);
    evemu_delete(dev);
    return f;
}

fake_evdev_t *fake_evdev_new_from_desc(const evemu_desc_t *d)
{
    FILE *fp = tmpfile();
    if (!fp) return NULL;
    fake_evdev_t *f = NULL;
    if (evemu_desc_write(d, fp) == 0 && fflush(fp) == 0) {
        rewind(fp);
        f = fake_from_stream(fp);
    }
    fclose(fp);
    return f;
}

fake_evdev_t *fake_evdev_new_pen(void)
{
    return fake_evdev_new_from_desc(evemu_desc_pen());
}

fake_evdev_t *fake_evdev_new_from_file(const char *evemu_path)
{
    FILE *fp = fopen(evemu_path, "r");
    if (!fp) return NULL;
    fake_evdev_t *f = fake_from_stream(fp);
    fclose(fp);
    if (f && fake_evdev_load_recording(f, evemu_path) != 0) {
        fake_evdev_free(f);
        return NULL;
    }
    return f;
}

void fake_evdev_free(fake_evdev_t *f)
{
    if (!f) return;
    for (int i = 0; i < g_nfakes; i++)
        if (g_fakes[i] == f) {
            g_fakes[i] = g_fakes[--g_nfakes];
            break;
        }
    buffer_close(f);
    free(f->rec);
    free(f);
}

int fake_evdev_fd(fake_evdev_t *f)
{
    if (f->rfd < 0) return -1;
    return fcntl(f->rfd, F_DUPFD_CLOEXEC, 0);
}

int fake_evdev_create_node(fake_evdev_t *f, const char *path)
{
    int saved_bytes = f->pipe_bytes;
    buffer_close(f);
    f->pipe_bytes = saved_bytes;
    return buffer_fifo(f, path);
}

int fake_evdev_set_buffer(fake_evdev_t *f, int events)
{
    f->pipe_bytes = events * (int)sizeof(struct input_event);
    return fcntl(f->wfd, F_SETPIPE_SZ, f->pipe_bytes) < 0 ? -1 : 0;
}

void fake_evdev_vanish(fake_evdev_t *f)
{
    f->vanished = 1;
    /* the writer goes: a reader in poll() sees POLLHUP, as on unplug */
    if (f->wfd >= 0 && f->wfd != f->rfd) close(f->wfd);
    f->wfd = -1;
}

int fake_evdev_replug(fake_evdev_t *f, const char *path)
{
    if (f->vanished && f->rfd >= 0) {
        g_dead[g_dead_next].dev = f->st_dev;
        g_dead[g_dead_next].ino = f->st_ino;
        g_dead_next = (g_dead_next + 1) % FAKE_DEAD;
        if (g_ndead < FAKE_DEAD) g_ndead++;
    }
    buffer_close(f);
    state_reset(f);
    f->vanished = 0;
    return path ? buffer_fifo(f, path) : buffer_pipe(f);
}

int fake_evdev_vanished(const fake_evdev_t *f) { return f->vanished; }
long fake_evdev_overflows(const fake_evdev_t *f) { return f->overflows; }
long fake_evdev_discarded(const fake_evdev_t *f) { return f->discarded; }
const char *fake_evdev_name(const fake_evdev_t *f) { return f->name; }

int fake_evdev_abs_value(const fake_evdev_t *f, unsigned code)
{
    if (code >= ABS_CNT) return 0;
    if (code >= FAKE_MT_FIRST && code <= FAKE_MT_LAST && code != ABS_MT_SLOT && f->nslots > 0)
        return f->mt[f->abs[ABS_MT_SLOT].value][code - FAKE_MT_FIRST];
    return f->abs[code].value;
}

int fake_evdev_key_value(const fake_evdev_t *f, unsigned code)
{
    return code < KEY_CNT ? bit_get(f->keys, code) : 0;
}

/* ---- recordings ------------------------------------------------------- */
int fake_evdev_load_recording(fake_evdev_t *f, const char *evemu_path)
{
    FILE *fp = fopen(evemu_path, "r");
    if (!fp) return -1;
    free(f->rec);
    f->rec = NULL;
    f->nrec = f->rec_next = 0;
    int cap = 0;
    char line[512];
    uint64_t base = 0;
    int have_base = 0;
    while (fgets(line, sizeof line, fp)) {
        fake_rec_ev_t e;
        memset(&e, 0, sizeof e);
        unsigned long sec;
        unsigned usec, type, code;
        int value;
        if (strncmp(line, TM_REPLAY_VANISH_MARKER, strlen(TM_REPLAY_VANISH_MARKER)) == 0) {
            e.type = 0xffff;
            e.t_us = f->nrec ? f->rec[f->nrec - 1].t_us : 0;
        } else if (sscanf(line, "E: %lu.%6u %x %x %d", &sec, &usec, &type, &code, &value) == 5) {
            uint64_t t = (uint64_t)sec * 1000000u + usec;
            if (!have_base) { base = t; have_base = 1; }
            e.t_us = t >= base ? t - base : 0;
            e.type = (uint16_t)type;
            e.code = (uint16_t)code;
            e.value = value;
        } else {
            continue;
        }
        if (f->nrec == cap) {
            cap = cap ? cap * 2 : 1024;
            fake_rec_ev_t *nr = realloc(f->rec, (size_t)cap * sizeof *nr);
            if (!nr) { fclose(fp); return -1; }
            f->rec = nr;
        }
        f->rec[f->nrec++] = e;
    }
    fclose(fp);
    snprintf(f->rec_path, sizeof f->rec_path, "%s", evemu_path);
    return 0;
}

int fake_evdev_play(fake_evdev_t *f, uint32_t up_to_ms)
{
    int n = 0;
    uint64_t limit = (uint64_t)up_to_ms * 1000u;
    while (f->rec_next < f->nrec && f->rec[f->rec_next].t_us <= limit) {
        const fake_rec_ev_t *e = &f->rec[f->rec_next];
        if (e->type == 0xffff) {
            f->rec_next++;
            fake_evdev_vanish(f);
            return n;
        }
        if (f->vanished) return n ? n : -1;
        struct input_event ev;
        memset(&ev, 0, sizeof ev);
        ev.type = e->type;
        ev.code = e->code;
        ev.value = e->value;
        fake_evdev_write(f, &ev, 1);
        f->rec_next++;
        n++;
    }
    return n;
}

int fake_evdev_play_done(const fake_evdev_t *f)
{
    return f->rec_next >= f->nrec;
}

uint32_t fake_evdev_play_duration(const fake_evdev_t *f)
{
    return f->nrec ? (uint32_t)(f->rec[f->nrec - 1].t_us / 1000u) : 0;
}

int fake_evdev_write_recording(fake_evdev_t *f, const char *evemu_path, uint32_t up_to_ms)
{
    if (strcmp(f->rec_path, evemu_path) != 0 && fake_evdev_load_recording(f, evemu_path) != 0)
        return -1;
    return fake_evdev_play(f, up_to_ms);
}

/* ---- the system call overrides ------------------------------------------- */
static fake_evdev_t *fake_lookup(int fd)
{
    if (g_nfakes == 0 || fd < 0) return NULL;
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISFIFO(st.st_mode)) return NULL;
    for (int i = 0; i < g_nfakes; i++)
        if (g_fakes[i]->st_ino == st.st_ino && g_fakes[i]->st_dev == st.st_dev)
            return g_fakes[i];
    return NULL;
}

static int fake_dead(int fd)
{
    struct stat st;
    if (g_ndead == 0 || fd < 0 || fstat(fd, &st) != 0 || !S_ISFIFO(st.st_mode)) return 0;
    for (int i = 0; i < g_ndead; i++)
        if (g_dead[i].ino == st.st_ino && g_dead[i].dev == st.st_dev) return 1;
    return 0;
}

/* What the kernel's bits_to_user and str_to_user return: bytes copied. */
static int copy_out(void *arg, const void *src, size_t have, size_t room)
{
    size_t n = have < room ? have : room;
    memcpy(arg, src, n);
    return (int)n;
}

static int copy_str(void *arg, const char *s, size_t room)
{
    if (room == 0) return 0;
    size_t n = strlen(s) + 1;
    if (n > room) n = room;
    memcpy(arg, s, n);
    ((char *)arg)[n - 1] = '\0';
    return (int)n;
}

static int fail_errno(int e)
{
    errno = e;
    return -1;
}

static int fake_ioctl(fake_evdev_t *f, unsigned long req, void *arg)
{
    if (f->vanished) return fail_errno(ENODEV);
    if (_IOC_TYPE(req) != 'E') return fail_errno(EINVAL);
    switch (req) {
    case EVIOCGVERSION: *(int *)arg = EV_VERSION; return 0;
    case EVIOCGID: memcpy(arg, &f->id, sizeof f->id); return 0;
    case EVIOCGREP:
        if (!bit_get(f->evbits, EV_REP)) return fail_errno(ENOSYS);
        memcpy(arg, f->rep, sizeof f->rep);
        return 0;
    case EVIOCSREP:
        if (!bit_get(f->evbits, EV_REP)) return fail_errno(ENOSYS);
        memcpy(f->rep, arg, sizeof f->rep);
        return 0;
    case EVIOCGRAB: return 0;
    case EVIOCREVOKE: return 0;
    case EVIOCGEFFECTS: *(int *)arg = 0; return 0;
    case EVIOCSCLOCKID: {
        int c = *(const int *)arg;
        if (c != CLOCK_REALTIME && c != CLOCK_MONOTONIC && c != CLOCK_BOOTTIME)
            return fail_errno(EINVAL);
        f->clock = c;
        return 0;
    }
    default: break;
    }
    unsigned nr = _IOC_NR(req);
    size_t size = _IOC_SIZE(req);
    if (_IOC_DIR(req) == _IOC_READ) {
        switch (nr) {
        case 0x06: return copy_str(arg, f->name, size);
        case 0x07: return copy_str(arg, f->phys, size);
        case 0x08: return fail_errno(ENOENT);          /* no unique id */
        case 0x09: return copy_out(arg, f->propbits, sizeof f->propbits, size);
        case 0x0a: {                                    /* EVIOCGMTSLOTS */
            uint32_t code;
            memcpy(&code, arg, sizeof code);
            if (f->nslots == 0 || code < FAKE_MT_FIRST || code > FAKE_MT_LAST) return fail_errno(EINVAL);
            int32_t *vals = (int32_t *)arg + 1;
            size_t max = size >= sizeof(uint32_t) ? (size - sizeof(uint32_t)) / sizeof(int32_t) : 0;
            for (size_t s = 0; s < (size_t)f->nslots && s < max; s++)
                vals[s] = f->mt[s][code - FAKE_MT_FIRST];
            return 0;
        }
        case 0x18: return copy_out(arg, f->keys, sizeof f->keys, size);
        case 0x19: return copy_out(arg, f->leds, sizeof f->leds, size);
        case 0x1a: return copy_out(arg, f->snds, sizeof f->snds, size);
        case 0x1b: return copy_out(arg, f->sws, sizeof f->sws, size);
        default: break;
        }
        if (nr >= 0x20 && nr < 0x20 + EV_CNT) {        /* EVIOCGBIT(type) */
            unsigned cnt;
            unsigned long *b = type_bits(f, nr - 0x20, &cnt);
            if (!b) return fail_errno(EINVAL);
            return copy_out(arg, b, NLONGS(cnt) * sizeof(long), size);
        }
        if (nr >= 0x40 && nr < 0x40 + ABS_CNT) {        /* EVIOCGABS(code) */
            unsigned c = nr - 0x40;
            struct input_absinfo ai = f->abs[c];
            if (c >= FAKE_MT_FIRST && c <= FAKE_MT_LAST && c != ABS_MT_SLOT && f->nslots > 0)
                ai.value = f->mt[f->abs[ABS_MT_SLOT].value][c - FAKE_MT_FIRST];
            copy_out(arg, &ai, sizeof ai, size);
            return 0;
        }
    }
    if (_IOC_DIR(req) == _IOC_WRITE && nr >= 0xc0 && nr < 0xc0 + ABS_CNT) {  /* EVIOCSABS */
        if (size < sizeof(struct input_absinfo)) return fail_errno(EINVAL);
        memcpy(&f->abs[nr - 0xc0], arg, sizeof(struct input_absinfo));
        return 0;
    }
    return fail_errno(EINVAL);
}

int ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    va_start(ap, req);
    void *arg = va_arg(ap, void *);
    va_end(ap);
    fake_evdev_t *f = fake_lookup(fd);
    if (f) return fake_ioctl(f, req, arg);
    if (fake_dead(fd)) return fail_errno(ENODEV);
    return (int)syscall(SYS_ioctl, fd, req, arg);
}

ssize_t read(int fd, void *buf, size_t n)
{
    fake_evdev_t *f = fake_lookup(fd);
    if (f && f->vanished) return fail_errno(ENODEV);
    if (!f && fake_dead(fd)) return fail_errno(ENODEV);
    return (ssize_t)syscall(SYS_read, fd, buf, n);
}
