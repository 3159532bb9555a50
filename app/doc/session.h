/* session.h — the session file: the whole animation, saved by atomic
 * replace and restored at start.  Format: SESSION.md beside this file.
 *
 * Save: write "<path>.tmp", fsync, rename over <path>, fsync the folder —
 * so at any instant <path> is either the old complete file or the new one.
 * Load: the file is read twice, streaming through a fixed buffer: the first
 * pass checks the header, sizes and CRC-32 without touching the document;
 * only a file that passes is loaded.  A file that fails is moved aside
 * (never deleted) by tm_session_quarantine.
 *
 * Every system call goes through a tm_fs_ops_t so tests can fail any of
 * them on purpose (style.md §18).  No allocation. */
#ifndef TM_SESSION_H
#define TM_SESSION_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>
#include "doc.h"

#define TM_SESSION_MAGIC "TMSESS\r\n"
#define TM_SESSION_VERSION 2      /* 2 adds the frames' skeletons; 1 is still read */
#define TM_SESSION_JOINTS 16

typedef struct {
    int (*open)(const char *path, int flags, int mode);
    ssize_t (*read)(int fd, void *buf, size_t n);
    ssize_t (*write)(int fd, const void *buf, size_t n);
    int (*fsync)(int fd);
    int (*close)(int fd);
    int (*rename)(const char *from, const char *to);
    int (*unlink)(const char *path);
    int (*mkdir)(const char *path, int mode);
    int (*rmdir)(const char *path);
} tm_fs_ops_t;

extern const tm_fs_ops_t tm_fs_posix;

typedef enum {
    TM_SESSION_OK = 0,
    TM_SESSION_MISSING,     /* no file: a fresh start, not an error          */
    TM_SESSION_UNREADABLE,  /* open/read failed                               */
    TM_SESSION_NOT_SESSION, /* wrong magic                                    */
    TM_SESSION_VERSION_NEWER,
    TM_SESSION_CORRUPT,     /* size, CRC or structure wrong                   */
    TM_SESSION_TOO_BIG,     /* valid, but larger than this build's pools      */
    TM_SESSION_WRITE_FAILED /* save: nothing replaced, the old file stands     */
} tm_session_status_t;

/* Scratch a save or load needs: the streaming buffer and the stroke index
 * map (fixed; lives in the app block). */
/* The skeleton of each frame (the moving hint's), saved with the frames:
 * the app fills it before a save and reads it after a load. */
typedef struct {
    uint8_t has[TM_MAX_FRAMES];
    uint32_t placed[TM_MAX_FRAMES];              /* bit j: joint j placed */
    float joints[TM_MAX_FRAMES][TM_SESSION_JOINTS][2];
} tm_session_skeletons_t;

typedef struct {
    tm_session_skeletons_t skel;
    uint8_t buf[TM_IO_BUFFER];
    uint32_t slot_index[TM_MAX_STROKES];   /* save: slot → table index + 1 */
    tm_stroke_id_t loaded[TM_MAX_STROKES]; /* load: table index → stroke   */
    tm_sample_t samples[TM_MAX_STROKE_SAMPLES];
    tm_vec2_t curve[3 * TM_MAX_STROKE_SAMPLES + 1];
} tm_session_scratch_t;

tm_session_status_t tm_session_save(const char *path, const tm_doc_t *doc,
                                    const tm_fs_ops_t *ops, tm_session_scratch_t *sc,
                                    char *err, size_t errlen);
/* Loads into doc (cleared first, history forgotten).  On any status other
 * than OK the document is left empty and err holds one sentence naming the
 * file and the problem (MISSING leaves err empty). */
tm_session_status_t tm_session_load(const char *path, tm_doc_t *doc,
                                    const tm_fs_ops_t *ops, tm_session_scratch_t *sc,
                                    char *err, size_t errlen);
/* Renames a bad session file to "<path>.bad-N" (first free N); returns 0 and
 * the new name, or -1. */
int tm_session_quarantine(const char *path, const tm_fs_ops_t *ops, char *moved_to,
                          size_t len);

#endif
