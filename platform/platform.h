/* platform.h — the small interface between the platform-blind core (app/)
 * and the machine: a display, pen input, a clock (design §7).
 *
 * Display backends, one file each, chosen by the Makefile's PLATFORM:
 *   platform/sdl/display_sdl.c            SDL2: desktop window, KMSDRM
 *                                         full screen, dummy/offscreen
 *   platform/headless/display_headless.c  in-memory framebuffer for tests
 * Input backends, used beside any display:
 *   platform/evdev/   libevdev pens and touch screens
 *   platform/replay/  evemu recordings decoded like a live pen
 * The display backend also reports its own mouse and touch events as a
 * fallback pen. */
#ifndef TM_PLATFORM_H
#define TM_PLATFORM_H

#include <stddef.h>
#include <stdint.h>
#include "tm_event.h"
#include "tm_rect.h"

typedef struct tm_display tm_display_t;

typedef struct {
    int width, height;      /* wanted size; 0 = the screen's own (full screen) */
    int fullscreen;
    const char *title;
} tm_display_config_t;

/* Opens the display.  Returns 0, or -1 with a sentence in err. */
int  tm_display_open(tm_display_t **out, const tm_display_config_t *cfg,
                     char *err, size_t errlen);
/* Window, keyboard, mouse and touch events since the last call. */
int  tm_display_poll(tm_display_t *d, tm_event_t *evs, int max);
void tm_display_size(const tm_display_t *d, int *w, int *h);
/* Shows the given rectangles of the framebuffer (XRGB8888, stride in
 * pixels).  n == 0 presents nothing. */
int  tm_display_present(tm_display_t *d, const uint32_t *fb, int stride,
                        const tm_rect_t *rects, int n);
/* Sleeps until about the next display frame (vsync where there is one). */
void tm_display_wait_frame(tm_display_t *d, uint32_t frame_ms);
void tm_display_close(tm_display_t *d);
/* Name of the backend, for logs ("sdl:x11", "sdl:KMSDRM", "headless"). */
const char *tm_display_name(const tm_display_t *d);

/* Monotonic milliseconds. */
uint32_t tm_clock_ms(void);

#endif
