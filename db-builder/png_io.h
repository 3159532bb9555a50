/* png_io.h — PNG in (and out, for dump) for db-builder: any PNG (grey, RGB, palette, alpha,
 * 16-bit) read as 8-bit grey through libpng's simplified API, then fitted to
 * the 300×300 database frame.  Builder-only; allocates. */
#ifndef TM_PNG_IO_H
#define TM_PNG_IO_H

#include <stdint.h>

/* Reads path into *out (malloc'd, w × h grey).  0 ok; on failure -1 and a
 * one-line reason in err. */
int png_io_read_grey(const char *path, uint8_t **out, int *w, int *h,
                     char *err, int err_len);

/* Fits a w × h grey image into size × size: scaled (area average when
 * shrinking, bilinear when growing) to fit the longer side, centred on
 * white.  An image already size × size is copied. */
void png_io_fit(const uint8_t *src, int w, int h, uint8_t *dst, int size);

/* Writes a w × h grey image (tracemove-db dump).  0 ok, -1 on failure. */
int png_io_write_grey(const char *path, const uint8_t *img, int w, int h);

#endif
