/* export.c — see export.h. */
#include "export.h"

#include <errno.h>
#include <fcntl.h>
#include <gif_lib.h>
#include <png.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "draw/render.h"

int tm_export_gif_delay(int fps, int frame)
{
    if (fps < 1) fps = 1;
    return (100 * (frame + 1)) / fps - (100 * frame) / fps;
}

/* ---- pixels ---------------------------------------------------------------- */
static void render_frame(const tm_doc_t *doc, const tm_frame_t *f, int size, uint32_t *px, uint8_t *mask)
{
    tm_image_t img = { px, size, size, size };
    tm_rect_t all = { 0, 0, size, size };
    tm_render_fill(&img, all, 0xffffffu);
    tm_xform_t xf = { (float)size / TM_DOC_SIZE, 0, 0 };
    tm_render_frame_strokes(&img, mask, doc, f, xf, all, 0x1b1b1fu, 255);
}

/* ---- output through the ops table --------------------------------------------- */
typedef struct {
    const tm_fs_ops_t *ops;
    int fd;
    int failed, err;
    size_t len;
    uint8_t buf[16384];
} out_t;

static int out_open(out_t *o, const tm_fs_ops_t *ops, const char *path)
{
    o->ops = ops;
    o->failed = o->err = 0;
    o->len = 0;
    o->fd = ops->open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (o->fd < 0) { o->failed = 1; o->err = errno; return -1; }
    return 0;
}

static void out_flush(out_t *o)
{
    size_t off = 0;
    while (!o->failed && off < o->len) {
        ssize_t k = o->ops->write(o->fd, o->buf + off, o->len - off);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) { o->failed = 1; o->err = k < 0 ? errno : ENOSPC; }
        else off += (size_t)k;
    }
    o->len = 0;
}

static void out_bytes(out_t *o, const void *p, size_t n)
{
    const uint8_t *b = p;
    while (n && !o->failed) {
        size_t k = sizeof o->buf - o->len < n ? sizeof o->buf - o->len : n;
        memcpy(o->buf + o->len, b, k);
        o->len += k; b += k; n -= k;
        if (o->len == sizeof o->buf) out_flush(o);
    }
}

static void out_printf(out_t *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void out_printf(out_t *o, const char *fmt, ...)
{
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (n > 0) out_bytes(o, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
}

/* Flushes, fsyncs and closes; 0 when every step worked (errno-like code in o->err). */
static int out_close(out_t *o)
{
    if (o->fd < 0) return -1;
    out_flush(o);
    if (!o->failed && o->ops->fsync(o->fd) != 0) { o->failed = 1; o->err = errno; }
    if (o->ops->close(o->fd) != 0 && !o->failed) { o->failed = 1; o->err = errno; }
    o->fd = -1;
    return o->failed ? -1 : 0;
}

static void png_out_write(png_structp png, png_bytep data, png_size_t n) { out_bytes(png_get_io_ptr(png), data, n); }
static void png_out_flush(png_structp png) { (void)png; }

static int write_png(out_t *o, const uint32_t *px, int w, int h)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    uint8_t *row = malloc((size_t)w * 3);
    if (!png || !info || !row || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(row);
        o->failed = 1;
        if (!o->err) o->err = EIO;
        return -1;
    }
    png_set_write_fn(png, o, png_out_write, png_out_flush);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            uint32_t p = px[(size_t)y * w + x];
            row[3 * x] = (uint8_t)(p >> 16);
            row[3 * x + 1] = (uint8_t)(p >> 8);
            row[3 * x + 2] = (uint8_t)p;
        }
        png_write_row(png, row);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(row);
    return o->failed ? -1 : 0;
}

static int write_svg(out_t *o, const tm_doc_t *doc, const tm_frame_t *f, int size)
{
    out_printf(o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %g %g\">\n"
                  "<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n"
                  "<g fill=\"none\" stroke=\"#1b1b1f\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n",
               size, size, (double)TM_DOC_SIZE, (double)TM_DOC_SIZE);
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, f->strokes[i]);
        if (!s || s->n_curve < 4) continue;
        const tm_vec2_t *c = tm_doc_stroke_curve(doc, s);
        const tm_sample_t *p = tm_doc_stroke_samples(doc, s);
        float pm = 0;
        for (uint32_t k = 0; k < s->n_samples; k++) pm += p[k].p;
        pm /= (float)s->n_samples;
        out_printf(o, "<path stroke-width=\"%.2f\" d=\"M%.2f %.2f", (double)tm_doc_ink_width(s->width, pm),
                   (double)c[0].x, (double)c[0].y);
        for (uint32_t k = 1; k + 2 < s->n_curve; k += 3)
            out_printf(o, " C%.2f %.2f %.2f %.2f %.2f %.2f", (double)c[k].x, (double)c[k].y, (double)c[k + 1].x,
                       (double)c[k + 1].y, (double)c[k + 2].x, (double)c[k + 2].y);
        out_printf(o, "\"/>\n");
    }
    out_printf(o, "</g>\n</svg>\n");
    return o->failed ? -1 : 0;
}

static int gif_out_write(GifFileType *g, const GifByteType *data, int n)
{
    out_t *o = g->UserData;
    out_bytes(o, data, (size_t)n);
    return o->failed ? 0 : n;
}

/* An animated GIF in 256 greys: the ink is grey on white, so the palette
 * is exact and no quantisation is needed. */
static int write_gif(out_t *o, const tm_doc_t *doc, int size, uint32_t *px, uint8_t *mask)
{
    int gerr = 0;
    GifFileType *g = EGifOpen(o, gif_out_write, &gerr);
    if (!g) { o->failed = 1; o->err = ENOMEM; return -1; }
    GifColorType colors[256];
    for (int i = 0; i < 256; i++) colors[i].Red = colors[i].Green = colors[i].Blue = (GifByteType)i;
    ColorMapObject *map = GifMakeMapObject(256, colors);
    GifByteType *row = malloc((size_t)size);
    int rc = -1;
    if (!map || !row) goto done;
    EGifSetGifVersion(g, true);
    if (EGifPutScreenDesc(g, size, size, 8, 255, map) == GIF_ERROR) goto done;
    /* loop for ever (NETSCAPE2.0 application extension) */
    static const GifByteType loop[3] = { 1, 0, 0 };
    if (EGifPutExtensionLeader(g, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
        EGifPutExtensionBlock(g, 11, "NETSCAPE2.0") == GIF_ERROR ||
        EGifPutExtensionBlock(g, 3, loop) == GIF_ERROR || EGifPutExtensionTrailer(g) == GIF_ERROR)
        goto done;
    for (uint32_t fi = 0; fi < doc->n_frames; fi++) {
        render_frame(doc, tm_doc_frame_at_c(doc, fi), size, px, mask);
        GraphicsControlBlock gcb = { DISPOSAL_UNSPECIFIED, false, tm_export_gif_delay(doc->fps, (int)fi),
                                     NO_TRANSPARENT_COLOR };
        GifByteType ext[4];
        EGifGCBToExtension(&gcb, ext);
        if (EGifPutExtension(g, GRAPHICS_EXT_FUNC_CODE, 4, ext) == GIF_ERROR) goto done;
        if (EGifPutImageDesc(g, 0, 0, size, size, false, NULL) == GIF_ERROR) goto done;
        for (int y = 0; y < size; y++) {
            for (int x = 0; x < size; x++) {
                uint32_t p = px[(size_t)y * size + x];
                row[x] = (GifByteType)((((p >> 16) & 255) * 77 + ((p >> 8) & 255) * 150 + (p & 255) * 29) >> 8);
            }
            if (EGifPutLine(g, row, size) == GIF_ERROR) goto done;
        }
    }
    rc = 0;
done:
    free(row);
    GifFreeMapObject(map);
    if (EGifCloseFile(g, &gerr) == GIF_ERROR) rc = -1;
    if (rc != 0 && !o->failed) { o->failed = 1; o->err = EIO; }
    return o->failed ? -1 : rc;
}

static void remove_tree(const tm_fs_ops_t *ops, const char *dir, int n_frames)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/animation.gif", dir);
    ops->unlink(p);
    for (int i = 1; i <= n_frames; i++) {
        snprintf(p, sizeof p, "%s/frame-%03d.png", dir, i);
        ops->unlink(p);
        snprintf(p, sizeof p, "%s/frame-%03d.svg", dir, i);
        ops->unlink(p);
    }
    ops->rmdir(dir);
}

int tm_export_run(const tm_doc_t *doc, const tm_export_opts_t *o, char *out, size_t outlen,
                  char *err, size_t errlen)
{
    const tm_fs_ops_t *ops = o->ops ? o->ops : &tm_fs_posix;
    struct stat st;
    char stamp[32], partial[768], final_dir[768], file[900];
    if (!o->folder || stat(o->folder, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "The export folder %s is not there (is the USB stick plugged in?); the drawing is kept.",
                 o->folder ? o->folder : "(none)");
        return -1;
    }
    int size = o->size > 0 && o->size <= 4096 ? o->size : 600;
    int n_frames = (int)doc->n_frames;
    time_t t = (time_t)o->now;
    struct tm tmv;
    gmtime_r(&t, &tmv);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tmv);
    snprintf(partial, sizeof partial, "%s/.partial-tracemove-%s-%ld", o->folder, stamp, (long)getpid());
    remove_tree(ops, partial, n_frames);
    if (ops->mkdir(partial, 0755) != 0) {
        snprintf(err, errlen, "Could not write to the export folder %s: %s; the drawing is kept.", o->folder,
                 strerror(errno));
        return -1;
    }
    uint32_t *px = malloc((size_t)size * size * 4);
    uint8_t *mask = calloc((size_t)size * size, 1);
    int rc = 0, failed_errno = 0;
    static out_t w;
    if (!px || !mask) { rc = -1; failed_errno = ENOMEM; }
    if (rc == 0 && (o->formats & TM_EXPORT_GIF)) {
        snprintf(file, sizeof file, "%s/animation.gif", partial);
        if (out_open(&w, ops, file) != 0 || write_gif(&w, doc, size, px, mask) != 0 || out_close(&w) != 0) {
            if (w.fd >= 0) out_close(&w);
            rc = -1;
            failed_errno = w.err ? w.err : EIO;
        }
    }
    for (int fi = 0; rc == 0 && fi < n_frames; fi++) {
        const tm_frame_t *f = tm_doc_frame_at_c(doc, (uint32_t)fi);
        if (o->formats & TM_EXPORT_PNG) {
            render_frame(doc, f, size, px, mask);
            snprintf(file, sizeof file, "%s/frame-%03d.png", partial, fi + 1);
            if (out_open(&w, ops, file) != 0 || write_png(&w, px, size, size) != 0 || out_close(&w) != 0) {
                if (w.fd >= 0) out_close(&w);
                rc = -1;
                failed_errno = w.err ? w.err : EIO;
            }
        }
        if (rc == 0 && (o->formats & TM_EXPORT_SVG)) {
            snprintf(file, sizeof file, "%s/frame-%03d.svg", partial, fi + 1);
            if (out_open(&w, ops, file) != 0 || write_svg(&w, doc, f, size) != 0 || out_close(&w) != 0) {
                if (w.fd >= 0) out_close(&w);
                rc = -1;
                failed_errno = w.err ? w.err : EIO;
            }
        }
    }
    free(px);
    free(mask);
    if (rc == 0) {
        int dfd = ops->open(partial, O_RDONLY | O_DIRECTORY | O_CLOEXEC, 0);
        if (dfd < 0 || ops->fsync(dfd) != 0) { rc = -1; failed_errno = errno; }
        if (dfd >= 0) ops->close(dfd);
    }
    /* the final name: exclusive, with a counter when the second is taken */
    for (int n = 0; rc == 0; n++) {
        if (n == 0) snprintf(final_dir, sizeof final_dir, "%s/tracemove-%s", o->folder, stamp);
        else snprintf(final_dir, sizeof final_dir, "%s/tracemove-%s-%d", o->folder, stamp, n + 1);
        if (n > 1000) { rc = -1; failed_errno = EEXIST; break; }
        if (stat(final_dir, &st) == 0) continue;
        if (ops->rename(partial, final_dir) == 0) break;
        if (errno != EEXIST && errno != ENOTEMPTY) { rc = -1; failed_errno = errno; }
    }
    if (rc != 0) {
        remove_tree(ops, partial, n_frames);
        snprintf(err, errlen, "Could not save the animation to %s: %s; the drawing is kept.", o->folder,
                 strerror(failed_errno));
        return -1;
    }
    int dfd = ops->open(o->folder, O_RDONLY | O_DIRECTORY | O_CLOEXEC, 0);
    if (dfd >= 0) { ops->fsync(dfd); ops->close(dfd); }
    snprintf(out, outlen, "%s", final_dir);
    return 0;
}

/* ---- in a child process ---------------------------------------------------- */
int tm_export_start(tm_export_job_t *job, const tm_doc_t *doc, const tm_export_opts_t *o,
                    char *err, size_t errlen)
{
    int fds[2];
    memset(job, 0, sizeof *job);
    job->pid = -1;
    if (pipe2(fds, O_CLOEXEC) != 0) {
        snprintf(err, errlen, "Could not start saving: %s.", strerror(errno));
        return -1;
    }
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        snprintf(err, errlen, "Could not start saving: %s.", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        close(fds[0]);
        char msg[768], path[768];
        int rc = tm_export_run(doc, o, path, sizeof path, msg, sizeof msg);
        char line[800];
        int n = snprintf(line, sizeof line, "%c%s", rc == 0 ? '+' : '-', rc == 0 ? path : msg);
        if (n > 0 && write(fds[1], line, (size_t)n) < 0) _exit(3);
        _exit(rc == 0 ? 0 : 1);
    }
    close(fds[1]);
    fcntl(fds[0], F_SETFL, O_NONBLOCK);
    job->pid = pid;
    job->pipe_fd = fds[0];
    return 0;
}

int tm_export_poll(tm_export_job_t *job)
{
    if (job->pid <= 0) return 1;
    size_t have = strlen(job->result);
    ssize_t k;
    while (have + 1 < sizeof job->result &&
           (k = read(job->pipe_fd, job->result + have, sizeof job->result - 1 - have)) > 0) {
        have += (size_t)k;
        job->result[have] = 0;
    }
    int status;
    pid_t r = waitpid(job->pid, &status, WNOHANG);
    if (r == 0) return 0;
    while (have + 1 < sizeof job->result &&
           (k = read(job->pipe_fd, job->result + have, sizeof job->result - 1 - have)) > 0) {
        have += (size_t)k;
        job->result[have] = 0;
    }
    close(job->pipe_fd);
    job->pid = 0;
    job->ok = r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0 && job->result[0] == '+';
    if (job->result[0] == '+' || job->result[0] == '-')
        memmove(job->result, job->result + 1, strlen(job->result));
    else
        snprintf(job->result, sizeof job->result, "Saving stopped unexpectedly; the drawing is kept.");
    return 1;
}

int tm_export_png_file(const char *path, const uint32_t *px, int w, int h)
{
    static out_t o;
    if (out_open(&o, &tm_fs_posix, path) != 0) return -1;
    if (write_png(&o, px, w, h) != 0) { out_close(&o); return -1; }
    return out_close(&o);
}
