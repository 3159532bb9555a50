/* display_headless.c — the in-memory display backend (style.md §4): a full
 * backend that presents into its own framebuffer copy, so tests see exactly
 * the pixels a screen would.  No window, no input of its own; tests inject
 * events.  TRACEMOVE_HEADLESS_SIZE=WxH picks the size when none is asked. */
#include "platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "tm_config.h"

struct tm_display {
    int w, h;
    uint64_t presents;
    uint32_t px[TM_MAX_SCREEN_W * TM_MAX_SCREEN_H];
};

static struct tm_display headless_display;

int tm_display_open(tm_display_t **out, const tm_display_config_t *cfg, char *err, size_t errlen)
{
    tm_display_t *d = &headless_display;
    int w = cfg->width, h = cfg->height;
    const char *env = getenv("TRACEMOVE_HEADLESS_SIZE");
    if ((w <= 0 || h <= 0) && env && sscanf(env, "%dx%d", &w, &h) != 2) w = h = 0;
    if (w <= 0 || h <= 0) { w = 1280; h = 800; }
    if (w > TM_MAX_SCREEN_W || h > TM_MAX_SCREEN_H) {
        snprintf(err, errlen, "The headless display cannot be %dx%d (at most %dx%d).", w, h,
                 TM_MAX_SCREEN_W, TM_MAX_SCREEN_H);
        return -1;
    }
    d->w = w;
    d->h = h;
    d->presents = 0;
    memset(d->px, 0, sizeof d->px);
    *out = d;
    return 0;
}

int tm_display_poll(tm_display_t *d, tm_event_t *evs, int max) { (void)d; (void)evs; (void)max; return 0; }

void tm_display_size(const tm_display_t *d, int *w, int *h) { *w = d->w; *h = d->h; }

int tm_display_present(tm_display_t *d, const uint32_t *fb, int stride, const tm_rect_t *rects, int n)
{
    for (int i = 0; i < n; i++) {
        tm_rect_t r = tm_rect_intersect(rects[i], (tm_rect_t){ 0, 0, d->w, d->h });
        for (int y = r.y; y < r.y + r.h; y++)
            memcpy(d->px + (size_t)y * d->w + r.x, fb + (size_t)y * stride + r.x, (size_t)r.w * 4);
    }
    if (n) d->presents++;
    return 0;
}

void tm_display_wait_frame(tm_display_t *d, uint32_t frame_ms) { (void)d; (void)frame_ms; }

void tm_display_close(tm_display_t *d) { (void)d; }

const char *tm_display_name(const tm_display_t *d) { (void)d; return "headless"; }

uint32_t tm_clock_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

/* For tests: the presented pixels. */
const uint32_t *tm_headless_pixels(const tm_display_t *d, int *w, int *h)
{
    *w = d->w;
    *h = d->h;
    return d->px;
}
