/* golden.c — see golden.h.  PNG through libpng. */
#include "golden.h"

#include "doc/export.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int golden_write_png(const char *path, const uint32_t *px, int w, int h, int stride)
{
    /* the app's own PNG writer (app/doc/export.c), on a contiguous copy */
    uint32_t *copy = malloc((size_t)w * h * 4);
    if (!copy) return -1;
    for (int y = 0; y < h; y++) memcpy(copy + (size_t)y * w, px + (size_t)y * stride, (size_t)w * 4);
    int rc = tm_export_png_file(path, copy, w, h);
    free(copy);
    return rc;
}

int golden_read_png(const char *path, uint32_t **out, int *w, int *h)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) return -1;
    img.format = PNG_FORMAT_BGRA;   /* little-endian 0xAARRGGBB words */
    uint32_t *px = malloc(PNG_IMAGE_SIZE(img));
    if (!px || !png_image_finish_read(&img, NULL, px, 0, NULL)) {
        free(px);
        png_image_free(&img);
        return -1;
    }
    *w = (int)img.width;
    *h = (int)img.height;
    for (size_t i = 0; i < (size_t)*w * *h; i++) px[i] &= 0xffffffu;
    *out = px;
    return 0;
}

int golden_check(const char *name, const uint32_t *px, int w, int h, int stride,
                 int tol, int max_differing, golden_diff_t *diff, char *why, int whylen)
{
    char ref[512], fail[512];
    snprintf(ref, sizeof ref, "tests/golden/%s.png", name);
    memset(diff, 0, sizeof *diff);
    const char *upd = getenv("GOLDEN_UPDATE");
    if (upd && strcmp(upd, "1") == 0) {
        if (golden_write_png(ref, px, w, h, stride) != 0) {
            snprintf(why, (size_t)whylen, "cannot write %s", ref);
            return -1;
        }
        return 0;
    }
    uint32_t *g;
    int gw, gh;
    if (golden_read_png(ref, &g, &gw, &gh) != 0) {
        snprintf(why, (size_t)whylen, "no reference %s (run with GOLDEN_UPDATE=1 to create it)", ref);
        return -1;
    }
    int rc = 0;
    if (gw != w || gh != h) {
        snprintf(why, (size_t)whylen, "%s is %dx%d, rendered %dx%d", ref, gw, gh, w, h);
        rc = -1;
    } else {
        double sum = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                uint32_t a = px[(size_t)y * stride + x] & 0xffffffu, b = g[(size_t)y * w + x];
                int d = 0;
                for (int s = 0; s < 24; s += 8) {
                    int c = abs((int)((a >> s) & 255) - (int)((b >> s) & 255));
                    if (c > d) d = c;
                }
                sum += d;
                if (d > diff->max_delta) diff->max_delta = d;
                if (d > tol) diff->differing++;
            }
        diff->mean_delta = sum / ((double)w * h);
        if (diff->differing > max_differing) {
            snprintf(why, (size_t)whylen, "%d pixels differ by more than %d from %s (max %d)",
                     diff->differing, tol, ref, diff->max_delta);
            rc = -1;
        }
    }
    if (rc != 0) {
        mkdir("build", 0755);
        mkdir("build/golden-fail", 0755);
        snprintf(fail, sizeof fail, "build/golden-fail/%s.png", name);
        golden_write_png(fail, px, w, h, stride);
    }
    free(g);
    return rc;
}
