/* golden.h — golden-image comparison for the headless renderer
 * (style.md §16): XRGB8888 pixels against a stored PNG at a fixed size,
 * within a tolerance; GOLDEN_UPDATE=1 rewrites the reference instead. */
#ifndef TM_GOLDEN_H
#define TM_GOLDEN_H

#include <stdint.h>

/* Writes pixels (stride in pixels) as an RGB PNG; 0 on success. */
int golden_write_png(const char *path, const uint32_t *px, int w, int h, int stride);
/* Reads an RGB/RGBA/grey PNG into XRGB8888 (*px malloc'd; caller frees). */
int golden_read_png(const char *path, uint32_t **px, int *w, int *h);

typedef struct {
    int differing;          /* pixels whose channels differ by more than tol */
    int max_delta;          /* largest channel difference                    */
    double mean_delta;
} golden_diff_t;

/* Compares pixels with tests/golden/<name>.png.  Passes (returns 0) when the
 * sizes match and at most max_differing pixels differ by more than tol in
 * any channel.  On failure writes build/golden-fail/<name>.png (actual) for
 * a person to look at, and describes the difference in why.  With
 * GOLDEN_UPDATE=1 writes the reference and returns 0. */
int golden_check(const char *name, const uint32_t *px, int w, int h, int stride,
                 int tol, int max_differing, golden_diff_t *diff, char *why, int whylen);

#endif
