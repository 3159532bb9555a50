/* skelfile.h — a tiny JSON reader and writer for sketch skeletons, for the
 * headless CLI (`tracemove predict --skeleton FILE`).
 *
 * Input, one skeleton:
 *     {"joints": {"root": [300, 400], "spine": [300, 330], ...}}
 * with every joint id of skeleton.h ("root", "spine", "neck", "head",
 * "l_shoulder", ..., "r_ankle") exactly once, each a pair of finite numbers
 * (document units, y down).  Other top-level members are skipped (any JSON
 * value, nested at most TM_SKELFILE_MAX_DEPTH deep).  Anything else —
 * unknown or repeated joint, missing joint, a number that is not finite or
 * beyond ±1e7, trailing bytes, a file above TM_SKELFILE_MAX_BYTES — is an
 * error reported as one line "NAME:LINE: what is wrong".
 *
 * Output, predicted skeletons:
 *     {"frames": [{"joints": {"root": [x, y], ...}}, ...]}
 * one frame a line.
 *
 * No allocation (the loader reads into a stack buffer of the size limit).
 * Depends on skeleton.h, moving_hint.h (tm_sketch_skeleton_t), libc. */
#ifndef TM_SKELFILE_H
#define TM_SKELFILE_H

#include <stddef.h>
#include <stdio.h>

#include "motion/moving_hint.h"

#ifndef TM_SKELFILE_MAX_BYTES
#define TM_SKELFILE_MAX_BYTES (16 * 1024)
#endif
#define TM_SKELFILE_MAX_DEPTH 16
#define TM_SKELFILE_ERR_MAX 256   /* a good size for err buffers */

typedef enum {
    TM_SKELFILE_OK = 0,
    TM_SKELFILE_ERR_ARGUMENT,
    TM_SKELFILE_ERR_IO,          /* cannot open or read the file      */
    TM_SKELFILE_ERR_LIMIT,       /* file too large, nesting too deep   */
    TM_SKELFILE_ERR_SYNTAX,      /* not the JSON this reader accepts   */
    TM_SKELFILE_ERR_JOINT,       /* unknown, repeated or missing joint */
    TM_SKELFILE_ERR_VALUE        /* a coordinate is not a usable number */
} tm_skelfile_status_t;

/* Parses size bytes (need not be NUL-terminated).  name is used in the
 * error.  On success every joint of out is set and placed. */
tm_skelfile_status_t tm_skelfile_parse(const char *data, size_t size,
                                       const char *name,
                                       tm_sketch_skeleton_t *out, char *err,
                                       size_t err_size);

/* Reads and parses the file at path (named in the error). */
tm_skelfile_status_t tm_skelfile_load(const char *path,
                                      tm_sketch_skeleton_t *out, char *err,
                                      size_t err_size);

/* Formats one skeleton as {"joints": {...}} into buf (snprintf rules:
 * returns the length it needs, writes at most size bytes, NUL-terminated). */
size_t tm_skelfile_format_skeleton(char *buf, size_t size,
                                   const tm_sketch_skeleton_t *s);

/* Writes {"frames": [...]} for n skeletons to f; 0 on success, −1 on a
 * write error. */
int tm_skelfile_write_frames(FILE *f, const tm_sketch_skeleton_t *frames,
                             int n);

#endif
