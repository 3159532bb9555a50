/* display_headless.h — what the headless backend adds for tests. */
#ifndef TM_DISPLAY_HEADLESS_H
#define TM_DISPLAY_HEADLESS_H
#include "platform.h"
/* The pixels presented so far (XRGB8888, stride = width). */
const uint32_t *tm_headless_pixels(const tm_display_t *d, int *w, int *h);
#endif
