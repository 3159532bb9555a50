/* session.c — see session.h; the byte layout is in SESSION.md beside it. */
#include "session.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

static int posix_open(const char *p, int f, int m) { return open(p, f, m); }
static int posix_rename(const char *a, const char *b) { return rename(a, b); }
static int posix_mkdir(const char *p, int m) { return mkdir(p, (mode_t)m); }
const tm_fs_ops_t tm_fs_posix = { posix_open, read, write, fsync, close, posix_rename, unlink,
                                  posix_mkdir, rmdir };

#define HEADER_SIZE 32u
#define COORD_LIMIT (TM_DOC_SIZE * 16.0f)

/* ---- little-endian helpers ------------------------------------------------ */
static void put_u32(uint8_t *p, uint32_t v)
{ p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24); }
static uint32_t get_u32(const uint8_t *p)
{ return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static uint32_t f2u(float f) { uint32_t u; memcpy(&u, &f, 4); return u; }
static float u2f(uint32_t u) { float f; memcpy(&f, &u, 4); return f; }

typedef struct { char *err; size_t errlen; const char *path; } report_t;
static tm_session_status_t load_pass(const char *path, tm_doc_t *doc, const tm_fs_ops_t *ops,
                                     tm_session_scratch_t *sc, const report_t *rep);

/* ---- writer: pass 0 only counts and checksums, pass 1 writes -------------- */
typedef struct {
    const tm_fs_ops_t *ops;
    int fd;                 /* -1 in the counting pass */
    uint8_t *buf;
    size_t len;
    uint64_t total;
    uint32_t crc;
    int failed;
    int err;
} writer_t;

static void w_flush(writer_t *w)
{
    if (w->fd >= 0 && w->len && !w->failed) {
        size_t off = 0;
        while (off < w->len) {
            ssize_t k = w->ops->write(w->fd, w->buf + off, w->len - off);
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) { w->failed = 1; w->err = k < 0 ? errno : ENOSPC; break; }
            off += (size_t)k;
        }
    }
    w->len = 0;
}

static void w_u32(writer_t *w, uint32_t v)
{
    if (w->len + 4 > TM_IO_BUFFER) w_flush(w);
    uint8_t b[4];
    put_u32(b, v);
    w->crc = (uint32_t)crc32(w->crc, b, 4);
    w->total += 4;
    memcpy(w->buf + w->len, b, 4);
    w->len += 4;
}

/* A frame's skeleton is saved when it has one whose joints are all finite
 * numbers (a joint the reader would refuse is never written); finite joints
 * beyond the reader's range are clamped onto it. */
static int skeleton_saved(const tm_session_scratch_t *sc, uint32_t f)
{
    if (!sc->skel.has[f]) return 0;
    for (int j = 0; j < TM_SESSION_JOINTS; j++)
        if (!isfinite(sc->skel.joints[f][j][0]) || !isfinite(sc->skel.joints[f][j][1])) return 0;
    return 1;
}

static float bounded(float v) { return v > COORD_LIMIT ? COORD_LIMIT : v < -COORD_LIMIT ? -COORD_LIMIT : v; }

static void write_payload(writer_t *w, const tm_doc_t *doc, tm_session_scratch_t *sc)
{
    /* The stroke table: every stroke of every frame once, in first-use order
     * (duplicated frames share strokes in memory and in the file). */
    memset(sc->slot_index, 0, sizeof sc->slot_index);
    uint32_t n_strokes = 0;
    for (uint32_t f = 0; f < doc->n_frames; f++) {
        const tm_frame_t *fr = tm_doc_frame_at_c(doc, f);
        for (uint32_t i = 0; i < fr->n; i++) {
            uint32_t slot = fr->strokes[i] & 0xffffu;
            if (!sc->slot_index[slot]) sc->slot_index[slot] = ++n_strokes;
        }
    }
    w_u32(w, (uint32_t)doc->fps);
    w_u32(w, doc->n_frames);
    w_u32(w, doc->cur);
    w_u32(w, n_strokes);
    /* strokes in table order: walk the frames again, emitting first uses */
    uint32_t next = 1;
    for (uint32_t f = 0; f < doc->n_frames; f++) {
        const tm_frame_t *fr = tm_doc_frame_at_c(doc, f);
        for (uint32_t i = 0; i < fr->n; i++) {
            uint32_t slot = fr->strokes[i] & 0xffffu;
            if (sc->slot_index[slot] != next) continue;
            next++;
            const tm_stroke_t *s = tm_doc_stroke_c(doc, fr->strokes[i]);
            const tm_sample_t *p = tm_doc_stroke_samples(doc, s);
            const tm_vec2_t *c = tm_doc_stroke_curve(doc, s);
            w_u32(w, s->n_samples);
            w_u32(w, s->n_curve);
            w_u32(w, f2u(s->width));
            w_u32(w, (uint32_t)(int32_t)s->bone);
            for (uint32_t k = 0; k < s->n_samples; k++) {
                w_u32(w, f2u(p[k].x)); w_u32(w, f2u(p[k].y));
                w_u32(w, f2u(p[k].p)); w_u32(w, p[k].t);
            }
            for (uint32_t k = 0; k < s->n_curve; k++) {
                w_u32(w, f2u(c[k].x)); w_u32(w, f2u(c[k].y));
            }
        }
    }
    for (uint32_t f = 0; f < doc->n_frames; f++) {
        const tm_frame_t *fr = tm_doc_frame_at_c(doc, f);
        w_u32(w, fr->n);
        for (uint32_t i = 0; i < fr->n; i++) w_u32(w, sc->slot_index[fr->strokes[i] & 0xffffu] - 1);
    }
    /* version 2: the frames' skeletons */
    uint32_t n_skel = 0;
    for (uint32_t f = 0; f < doc->n_frames; f++) n_skel += skeleton_saved(sc, f);
    w_u32(w, n_skel);
    for (uint32_t f = 0; f < doc->n_frames; f++) {
        if (!skeleton_saved(sc, f)) continue;
        w_u32(w, f);
        w_u32(w, sc->skel.placed[f] & ((1u << TM_SESSION_JOINTS) - 1));
        for (int j = 0; j < TM_SESSION_JOINTS; j++) {
            w_u32(w, f2u(bounded(sc->skel.joints[f][j][0])));
            w_u32(w, f2u(bounded(sc->skel.joints[f][j][1])));
        }
    }
}

tm_session_status_t tm_session_save(const char *path, const tm_doc_t *doc,
                                    const tm_fs_ops_t *ops, tm_session_scratch_t *sc,
                                    char *err, size_t errlen)
{
    char tmp[TM_PATH_MAX + 8];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        snprintf(err, errlen, "The session path %s is too long.", path);
        return TM_SESSION_WRITE_FAILED;
    }
    writer_t count = { ops, -1, sc->buf, 0, 0, 0, 0, 0 };
    write_payload(&count, doc, sc);

    int fd = ops->open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        snprintf(err, errlen, "Could not save the session to %s: %s.", tmp, strerror(errno));
        return TM_SESSION_WRITE_FAILED;
    }
    writer_t w = { ops, fd, sc->buf, 0, 0, 0, 0, 0 };
    memcpy(w.buf, TM_SESSION_MAGIC, 8);
    put_u32(w.buf + 8, TM_SESSION_VERSION);
    put_u32(w.buf + 12, HEADER_SIZE);
    put_u32(w.buf + 16, (uint32_t)count.total);
    put_u32(w.buf + 20, (uint32_t)(count.total >> 32));
    put_u32(w.buf + 24, count.crc);
    put_u32(w.buf + 28, (uint32_t)crc32(0, w.buf, 28));
    w.len = HEADER_SIZE;
    write_payload(&w, doc, sc);
    w_flush(&w);
    if (!w.failed && (w.crc != count.crc || w.total != count.total)) { w.failed = 1; w.err = EIO; }
    if (!w.failed && ops->fsync(fd) != 0) { w.failed = 1; w.err = errno; }
    if (ops->close(fd) != 0 && !w.failed) { w.failed = 1; w.err = errno; }
    if (!w.failed) {
        /* Whatever is saved must load: the new copy is read back with the
         * reader's own rules before it replaces the old file. */
        char why[TM_PATH_MAX + 200];
        report_t rep = { why, sizeof why, tmp };
        why[0] = 0;
        if (load_pass(tmp, NULL, ops, sc, &rep) != TM_SESSION_OK) {
            ops->unlink(tmp);
            size_t k = strlen(why);
            if (k && why[k - 1] == '.') why[k - 1] = 0;
            snprintf(err, errlen, "Could not save the session to %s, because the new copy would not load back (%s); the last saved copy is kept.",
                     path, why);
            return TM_SESSION_WRITE_FAILED;
        }
    }
    if (!w.failed && ops->rename(tmp, path) != 0) { w.failed = 1; w.err = errno; }
    if (w.failed) {
        ops->unlink(tmp);
        snprintf(err, errlen, "Could not save the session to %s: %s; the last saved copy is kept.",
                 path, strerror(w.err));
        return TM_SESSION_WRITE_FAILED;
    }
    /* Make the rename itself durable: fsync the folder. */
    char dir[TM_PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) { if (slash == dir) slash[1] = 0; else *slash = 0; } else snprintf(dir, sizeof dir, ".");
    int dfd = ops->open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC, 0);
    if (dfd >= 0) { ops->fsync(dfd); ops->close(dfd); }
    return TM_SESSION_OK;
}

/* ---- reader ------------------------------------------------------------------ */
typedef struct {
    const tm_fs_ops_t *ops;
    int fd;
    uint8_t *buf;
    size_t len, pos;
    uint64_t left;          /* payload bytes not yet consumed */
    uint32_t crc;
    int io_error, short_file;
} reader_t;

static int r_fill(reader_t *r, size_t want)
{
    if (r->len - r->pos >= want) return 1;
    memmove(r->buf, r->buf + r->pos, r->len - r->pos);
    r->len -= r->pos;
    r->pos = 0;
    while (r->len < want) {
        ssize_t k = r->ops->read(r->fd, r->buf + r->len, TM_IO_BUFFER - r->len);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) { r->io_error = errno; return 0; }
        if (k == 0) { r->short_file = 1; return 0; }
        r->len += (size_t)k;
    }
    return 1;
}

static int r_u32(reader_t *r, uint32_t *v)
{
    if (r->left < 4 || !r_fill(r, 4)) { r->short_file = 1; return 0; }
    *v = get_u32(r->buf + r->pos);
    r->crc = (uint32_t)crc32(r->crc, r->buf + r->pos, 4);
    r->pos += 4;
    r->left -= 4;
    return 1;
}

static int r_float(reader_t *r, float *f, float limit)
{
    uint32_t u;
    if (!r_u32(r, &u)) return 0;
    *f = u2f(u);
    return isfinite(*f) && fabsf(*f) <= limit;
}

#define BAD(status, ...)                                                   \
    do { snprintf(rep->err, rep->errlen, __VA_ARGS__); return status; } while (0)
/* A read that failed because the file ended says so, whatever it was for. */
#define BAD_OR_SHORT(...)                                                   \
    do {                                                                    \
        if (r->short_file) BAD(TM_SESSION_CORRUPT, "The session file %s is cut short.", rep->path); \
        BAD(TM_SESSION_CORRUPT, __VA_ARGS__);                               \
    } while (0)

/* Parses the payload; with doc == NULL only checks it. */
static tm_session_status_t parse_payload(reader_t *r, tm_doc_t *doc, tm_session_scratch_t *sc,
                                         const report_t *rep, uint32_t version)
{
    uint32_t fps, n_frames, cur, n_strokes;
    if (!r_u32(r, &fps) || !r_u32(r, &n_frames) || !r_u32(r, &cur) || !r_u32(r, &n_strokes))
        BAD(TM_SESSION_CORRUPT, "The session file %s is cut short.", rep->path);
    if (fps < 1 || fps > 120 || n_frames < 1 || cur >= n_frames)
        BAD(TM_SESSION_CORRUPT, "The session file %s has impossible frame settings.", rep->path);
    if (n_frames > TM_MAX_FRAMES || n_strokes > TM_MAX_STROKES)
        BAD(TM_SESSION_TOO_BIG, "The session file %s holds more frames or strokes than this station can (%u frames, %u strokes).",
            rep->path, n_frames, n_strokes);
    uint64_t total_samples = 0;
    for (uint32_t i = 0; i < n_strokes; i++) {
        uint32_t ns, nc, bone;
        float width;
        if (!r_u32(r, &ns) || !r_u32(r, &nc) || !r_float(r, &width, 1000.0f) || !r_u32(r, &bone))
            BAD_OR_SHORT("The session file %s has a broken stroke %u.", rep->path, i);
        if (ns < 1 || ns > TM_MAX_STROKE_SAMPLES || (nc && (nc < 4 || (nc - 1) % 3)) ||
            nc > 3 * TM_MAX_STROKE_SAMPLES + 1 || width <= 0 || (int32_t)bone < -1 || (int32_t)bone > 255)
            BAD(TM_SESSION_CORRUPT, "The session file %s has a stroke %u with impossible sizes.", rep->path, i);
        total_samples += ns;
        if (total_samples > TM_MAX_SAMPLES)
            BAD(TM_SESSION_TOO_BIG, "The session file %s holds more pen samples than this station can.", rep->path);
        for (uint32_t k = 0; k < ns; k++) {
            tm_sample_t *s = &sc->samples[k];
            if (!r_float(r, &s->x, COORD_LIMIT) || !r_float(r, &s->y, COORD_LIMIT) ||
                !r_float(r, &s->p, 1.0f) || !r_u32(r, &s->t) || s->p < 0)
                BAD_OR_SHORT("The session file %s has a bad sample in stroke %u.", rep->path, i);
        }
        for (uint32_t k = 0; k < nc; k++)
            if (!r_float(r, &sc->curve[k].x, COORD_LIMIT) || !r_float(r, &sc->curve[k].y, COORD_LIMIT))
                BAD_OR_SHORT("The session file %s has a bad curve in stroke %u.", rep->path, i);
        if (doc) {
            tm_doc_status_t st = tm_doc_stroke_create(doc, sc->samples, ns, nc ? sc->curve : NULL, nc,
                                                      width, &sc->loaded[i]);
            if (st != TM_DOC_OK)
                BAD(TM_SESSION_TOO_BIG, "The session file %s does not fit this station's memory: %s", rep->path,
                    tm_doc_status_text(st));
            tm_doc_stroke(doc, sc->loaded[i])->bone = (int16_t)(int32_t)bone;
        }
    }
    for (uint32_t f = 0; f < n_frames; f++) {
        uint32_t n;
        if (!r_u32(r, &n)) BAD(TM_SESSION_CORRUPT, "The session file %s is cut short.", rep->path);
        if (n > TM_MAX_FRAME_STROKES)
            BAD(TM_SESSION_TOO_BIG, "The session file %s has a frame with %u strokes, more than a frame can hold.", rep->path, n);
        if (doc && f > 0 && tm_doc_frame_push(doc) != TM_DOC_OK)
            BAD(TM_SESSION_TOO_BIG, "The session file %s has more frames than fit.", rep->path);
        for (uint32_t i = 0; i < n; i++) {
            uint32_t idx;
            if (!r_u32(r, &idx) || idx >= n_strokes)
                BAD_OR_SHORT("The session file %s has a frame that points at a missing stroke.", rep->path);
            if (doc) tm_doc_frame_append(doc, f, sc->loaded[idx]);
        }
    }
    if (doc) memset(&sc->skel, 0, sizeof sc->skel);
    if (version >= 2) {
        uint32_t n_skel, prev = 0;
        if (!r_u32(r, &n_skel) || n_skel > n_frames)
            BAD_OR_SHORT("The session file %s has a broken skeleton list.", rep->path);
        for (uint32_t k = 0; k < n_skel; k++) {
            uint32_t f, placed;
            float xy[TM_SESSION_JOINTS][2];
            if (!r_u32(r, &f) || !r_u32(r, &placed) || f >= n_frames || (k && f <= prev) ||
                placed >= (1u << TM_SESSION_JOINTS))
                BAD_OR_SHORT("The session file %s has a broken skeleton.", rep->path);
            prev = f;
            for (int j = 0; j < TM_SESSION_JOINTS; j++)
                if (!r_float(r, &xy[j][0], COORD_LIMIT) || !r_float(r, &xy[j][1], COORD_LIMIT))
                    BAD_OR_SHORT("The session file %s has a skeleton joint out of range.", rep->path);
            if (doc) {
                sc->skel.has[f] = 1;
                sc->skel.placed[f] = placed;
                memcpy(sc->skel.joints[f], xy, sizeof xy);
            }
        }
    }
    if (r->left != 0)
        BAD(TM_SESSION_CORRUPT, "The session file %s has %llu unexplained bytes at its end.", rep->path,
            (unsigned long long)r->left);
    if (doc) {
        doc->fps = (int)fps;
        doc->cur = cur;
    }
    return TM_SESSION_OK;
}

static tm_session_status_t load_pass(const char *path, tm_doc_t *doc, const tm_fs_ops_t *ops,
                                     tm_session_scratch_t *sc, const report_t *rep)
{
    int fd = ops->open(path, O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0) {
        if (errno == ENOENT) return TM_SESSION_MISSING;
        BAD(TM_SESSION_UNREADABLE, "The session file %s cannot be opened: %s.", path, strerror(errno));
    }
    reader_t r = { ops, fd, sc->buf, 0, 0, HEADER_SIZE, 0, 0, 0 };
    tm_session_status_t st = TM_SESSION_OK;
    if (!r_fill(&r, HEADER_SIZE)) {
        if (r.io_error) {
            snprintf(rep->err, rep->errlen, "The session file %s cannot be read: %s.", path, strerror(r.io_error));
            st = TM_SESSION_UNREADABLE;
        } else {
            snprintf(rep->err, rep->errlen, "The session file %s is too short to be a session.", path);
            st = TM_SESSION_CORRUPT;
        }
        ops->close(fd);
        return st;
    }
    const uint8_t *h = r.buf;
    uint32_t version = get_u32(h + 8);
    uint64_t payload = (uint64_t)get_u32(h + 16) | (uint64_t)get_u32(h + 20) << 32;
    uint32_t want_crc = get_u32(h + 24);
    if (memcmp(h, TM_SESSION_MAGIC, 8) != 0) {
        snprintf(rep->err, rep->errlen, "The file %s is not a TraceMove session.", path);
        st = TM_SESSION_NOT_SESSION;
    } else if (get_u32(h + 28) != (uint32_t)crc32(0, h, 28)) {
        snprintf(rep->err, rep->errlen, "The session file %s has a damaged header.", path);
        st = TM_SESSION_CORRUPT;
    } else if (version > TM_SESSION_VERSION) {
        snprintf(rep->err, rep->errlen, "The session file %s was written by a newer TraceMove (format %u; this one reads %u).",
                 path, version, TM_SESSION_VERSION);
        st = TM_SESSION_VERSION_NEWER;
    } else if (version < 1 || get_u32(h + 12) != HEADER_SIZE || payload > ((uint64_t)1 << 34)) {
        snprintf(rep->err, rep->errlen, "The session file %s has a damaged header.", path);
        st = TM_SESSION_CORRUPT;
    }
    if (st == TM_SESSION_OK) {
        r.pos = HEADER_SIZE;
        r.left = payload;
        st = parse_payload(&r, doc, sc, rep, version);
        if (st == TM_SESSION_OK && r.io_error) {
            snprintf(rep->err, rep->errlen, "The session file %s cannot be read: %s.", path, strerror(r.io_error));
            st = TM_SESSION_UNREADABLE;
        } else if (st == TM_SESSION_OK && r.crc != want_crc) {
            snprintf(rep->err, rep->errlen, "The session file %s is damaged (its checksum does not match).", path);
            st = TM_SESSION_CORRUPT;
        } else if (st == TM_SESSION_OK && (r.len > r.pos || r_fill(&r, 1))) {
            snprintf(rep->err, rep->errlen, "The session file %s is longer than its header says.", path);
            st = TM_SESSION_CORRUPT;
        } else if (st == TM_SESSION_CORRUPT && r.io_error) {
            snprintf(rep->err, rep->errlen, "The session file %s cannot be read: %s.", path, strerror(r.io_error));
            st = TM_SESSION_UNREADABLE;
        }
    }
    ops->close(fd);
    return st;
}

tm_session_status_t tm_session_load(const char *path, tm_doc_t *doc, const tm_fs_ops_t *ops,
                                    tm_session_scratch_t *sc, char *err, size_t errlen)
{
    report_t rep = { err, errlen, path };
    err[0] = 0;
    tm_doc_clear(doc);
    tm_session_status_t st = load_pass(path, NULL, ops, sc, &rep);
    if (st == TM_SESSION_OK) st = load_pass(path, doc, ops, sc, &rep);
    if (st != TM_SESSION_OK) {
        tm_doc_clear(doc);
        memset(&sc->skel, 0, sizeof sc->skel);
    }
    tm_doc_forget_history(doc);
    doc->changes = 0;
    return st;
}

int tm_session_quarantine(const char *path, const tm_fs_ops_t *ops, char *moved_to, size_t len)
{
    for (int n = 1; n < 1000; n++) {
        snprintf(moved_to, len, "%s.bad-%d", path, n);
        int fd = ops->open(moved_to, O_RDONLY | O_CLOEXEC, 0);
        if (fd >= 0) { ops->close(fd); continue; }
        if (errno != ENOENT) continue;
        return ops->rename(path, moved_to);
    }
    return -1;
}
