/* png_io.c — see png_io.h. */
#include "png_io.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int png_io_read_grey(const char *path, uint8_t **out, int *w, int *h,
                     char *err, int err_len)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    *out = NULL;
    if (!png_image_begin_read_from_file(&im, path)) {
        snprintf(err, (size_t)err_len, "%s is not a readable PNG (%s)", path, im.message);
        return -1;
    }
    if (im.width == 0 || im.height == 0 || im.width > 20000 || im.height > 20000) {
        snprintf(err, (size_t)err_len, "%s has an unusable size %ux%u", path, im.width, im.height);
        png_image_free(&im);
        return -1;
    }
    im.format = PNG_FORMAT_GRAY;
    uint8_t *buf = malloc((size_t)im.width * im.height);
    if (!buf) {
        snprintf(err, (size_t)err_len, "%s: out of memory", path);
        png_image_free(&im);
        return -1;
    }
    /* transparent pixels composite onto white paper */
    png_color white = { 255, 255, 255 };
    im.flags = 0;
    if (!png_image_finish_read(&im, (png_const_colorp)&white, buf, (png_int_32)im.width, NULL)) {
        snprintf(err, (size_t)err_len, "%s cannot be decoded (%s)", path, im.message);
        free(buf);
        return -1;
    }
    *out = buf;
    *w = (int)im.width;
    *h = (int)im.height;
    return 0;
}

void png_io_fit(const uint8_t *src, int w, int h, uint8_t *dst, int size)
{
    if (w == size && h == size) {
        memcpy(dst, src, (size_t)size * size);
        return;
    }
    memset(dst, 255, (size_t)size * size);
    double scale = (double)size / (w > h ? w : h);
    int ow = (int)(w * scale + 0.5), oh = (int)(h * scale + 0.5);
    if (ow < 1) ow = 1;
    if (oh < 1) oh = 1;
    int ox = (size - ow) / 2, oy = (size - oh) / 2;
    for (int y = 0; y < oh; y++)
        for (int x = 0; x < ow; x++) {
            double v;
            if (scale < 1.0) {                      /* area average */
                int x0 = (int)(x / scale), x1 = (int)((x + 1) / scale);
                int y0 = (int)(y / scale), y1 = (int)((y + 1) / scale);
                if (x1 > w) x1 = w;
                if (y1 > h) y1 = h;
                if (x1 <= x0) x1 = x0 + 1;
                if (y1 <= y0) y1 = y0 + 1;
                long sum = 0;
                for (int yy = y0; yy < y1; yy++)
                    for (int xx = x0; xx < x1; xx++) sum += src[yy * w + xx];
                v = (double)sum / ((x1 - x0) * (y1 - y0));
            } else {                                /* bilinear */
                double sx = (x + 0.5) / scale - 0.5, sy = (y + 0.5) / scale - 0.5;
                if (sx < 0) sx = 0;
                if (sy < 0) sy = 0;
                int ix = (int)sx, iy = (int)sy;
                int jx = ix + 1 < w ? ix + 1 : ix, jy = iy + 1 < h ? iy + 1 : iy;
                double fx = sx - ix, fy = sy - iy;
                v = (1 - fy) * ((1 - fx) * src[iy * w + ix] + fx * src[iy * w + jx]) +
                    fy * ((1 - fx) * src[jy * w + ix] + fx * src[jy * w + jx]);
            }
            dst[(oy + y) * size + ox + x] = (uint8_t)(v + 0.5);
        }
}

int png_io_write_grey(const char *path, const uint8_t *img, int w, int h)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    im.width = (png_uint_32)w;
    im.height = (png_uint_32)h;
    im.format = PNG_FORMAT_GRAY;
    int ok = png_image_write_to_file(&im, path, 0, img, w, NULL);
    png_image_free(&im);
    return ok ? 0 : -1;
}
