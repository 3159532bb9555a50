/* export.h — the visitor's animation out of the station: an animated GIF
 * (giflib), a PNG per frame (libpng) and an SVG per frame written from the
 * strokes' Bézier curves, at the project frame rate.
 *
 * Where: a new folder "tracemove-YYYYMMDD-HHMMSS[-N]" inside the configured
 * export folder; the name is made here, never taken from input, so it can
 * neither collide (mkdir is exclusive) nor escape the folder.  Atomic: the
 * files are written into a hidden ".partial-…" folder, fsynced, and the
 * folder renamed into place; a failure removes the partial folder and
 * leaves nothing behind.  The session is never touched.
 *
 * The codecs allocate, and the station must not after start-up, so the app
 * runs an export in a child process (tm_export_start: fork) and polls it
 * (tm_export_poll); the child sees a copy-on-write snapshot of the document.
 * tm_export_run does the work in the calling process (the child, tools and
 * tests). */
#ifndef TM_EXPORT_H
#define TM_EXPORT_H

#include <stddef.h>
#include <sys/types.h>
#include "doc.h"
#include "session.h"

enum { TM_EXPORT_GIF = 1, TM_EXPORT_PNG = 2, TM_EXPORT_SVG = 4, TM_EXPORT_ALL = 7 };

typedef struct {
    const char *folder;       /* the export folder (must exist)             */
    int formats;              /* TM_EXPORT_*                                */
    int size;                 /* output pixels (square), e.g. 600           */
    long long now;            /* time for the name (seconds since epoch)    */
    const tm_fs_ops_t *ops;   /* every file system call (NULL: POSIX); tests fail them */
} tm_export_opts_t;

/* Writes the animation; returns 0 and the new folder's path in out, or -1
 * with one sentence in err. */
int tm_export_run(const tm_doc_t *doc, const tm_export_opts_t *o, char *out, size_t outlen,
                  char *err, size_t errlen);

/* Background export from the app: returns 0 when the child started. */
typedef struct {
    pid_t pid;
    int pipe_fd;              /* the child's one-line result                */
    char result[768];
    int ok;
} tm_export_job_t;

int tm_export_start(tm_export_job_t *job, const tm_doc_t *doc, const tm_export_opts_t *o,
                    char *err, size_t errlen);
/* 0 while running; 1 when finished (job->ok, job->result hold the outcome). */
int tm_export_poll(tm_export_job_t *job);

/* Writes one RGB PNG (XRGB8888 pixels, stride = w); 0 on success. */
int tm_export_png_file(const char *path, const uint32_t *px, int w, int h);

/* The GIF frame delays in 1/100 s for fps: they alternate so that the
 * average rate is exact (12 fps: 8, 8, 9, 8, 8, 9, …).  Returns delays[i]. */
int tm_export_gif_delay(int fps, int frame);

#endif
