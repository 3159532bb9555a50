/* display_sdl.c — the SDL2 display backend: a window on a desktop, full
 * screen on KMSDRM at a console, and SDL's dummy/offscreen drivers with the
 * software renderer when headless.  The app's XRGB8888 framebuffer is
 * copied into a streaming texture, dirty rectangles only, then presented.
 * Mouse and touch become pen events (the fallback when no evdev pen is
 * found); keys become the core's shortcuts. */
#include "platform.h"

#include <SDL.h>
#include "tm_config.h"
#include <stdio.h>
#include <string.h>

struct tm_display {
    SDL_Window *win;
    SDL_Renderer *ren;
    SDL_Texture *tex;
    int w, h;
    int mouse_down;
    SDL_FingerID finger;
    int finger_down;
    char name[64];
};

static struct tm_display sdl_display;

int tm_display_open(tm_display_t **out, const tm_display_config_t *cfg, char *err, size_t errlen)
{
    tm_display_t *d = &sdl_display;
    memset(d, 0, sizeof *d);
    SDL_SetHint(SDL_HINT_VIDEO_MINIMIZE_ON_FOCUS_LOSS, "0");
    SDL_SetHint(SDL_HINT_TOUCH_MOUSE_EVENTS, "0");
    SDL_SetHint(SDL_HINT_MOUSE_TOUCH_EVENTS, "0");
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_TIMER) != 0) {
        snprintf(err, errlen, "No display could be opened (%s). On a server, run under xvfb-run or set SDL_VIDEODRIVER=offscreen.",
                 SDL_GetError());
        return -1;
    }
    const char *drv = SDL_GetCurrentVideoDriver();
    int console = drv && (strcmp(drv, "KMSDRM") == 0 || strcmp(drv, "kmsdrm") == 0);
    Uint32 flags = SDL_WINDOW_SHOWN | SDL_WINDOW_ALLOW_HIGHDPI;
    int w = cfg->width, h = cfg->height;
    if (cfg->fullscreen || console || w <= 0 || h <= 0) {
        SDL_DisplayMode mode;
        if (SDL_GetDesktopDisplayMode(0, &mode) == 0) { w = mode.w; h = mode.h; }
        if (cfg->fullscreen || console) flags |= SDL_WINDOW_FULLSCREEN_DESKTOP;
    }
    if (w <= 0 || h <= 0) { w = 1280; h = 800; }
    if (w > TM_MAX_SCREEN_W) w = TM_MAX_SCREEN_W;
    if (h > TM_MAX_SCREEN_H) h = TM_MAX_SCREEN_H;
    d->win = SDL_CreateWindow(cfg->title ? cfg->title : "TraceMove", SDL_WINDOWPOS_CENTERED,
                              SDL_WINDOWPOS_CENTERED, w, h, flags);
    if (!d->win) {
        snprintf(err, errlen, "The window could not be created: %s.", SDL_GetError());
        SDL_Quit();
        return -1;
    }
    d->ren = SDL_CreateRenderer(d->win, -1, SDL_RENDERER_PRESENTVSYNC);
    if (!d->ren) d->ren = SDL_CreateRenderer(d->win, -1, SDL_RENDERER_SOFTWARE);
    if (!d->ren) {
        snprintf(err, errlen, "No renderer for the window: %s.", SDL_GetError());
        SDL_DestroyWindow(d->win);
        SDL_Quit();
        return -1;
    }
    SDL_GetWindowSize(d->win, &d->w, &d->h);
    if (d->w > TM_MAX_SCREEN_W) d->w = TM_MAX_SCREEN_W;
    if (d->h > TM_MAX_SCREEN_H) d->h = TM_MAX_SCREEN_H;
    d->tex = SDL_CreateTexture(d->ren, SDL_PIXELFORMAT_RGB888, SDL_TEXTUREACCESS_STREAMING, d->w, d->h);
    if (!d->tex) {
        snprintf(err, errlen, "No texture for the window: %s.", SDL_GetError());
        SDL_DestroyRenderer(d->ren);
        SDL_DestroyWindow(d->win);
        SDL_Quit();
        return -1;
    }
    if (flags & SDL_WINDOW_FULLSCREEN_DESKTOP) SDL_ShowCursor(SDL_DISABLE);
    snprintf(d->name, sizeof d->name, "sdl:%s", drv ? drv : "?");
    *out = d;
    return 0;
}

static int key_of(SDL_Keycode k, Uint16 mod)
{
    int ctrl = (mod & KMOD_CTRL) != 0, shift = (mod & KMOD_SHIFT) != 0;
    switch (k) {
    case SDLK_z: return ctrl ? (shift ? TM_KEY_REDO : TM_KEY_UNDO) : 0;
    case SDLK_y: return ctrl ? TM_KEY_REDO : 0;
    case SDLK_s: return ctrl ? TM_KEY_SAVE : 0;
    case SDLK_RIGHT: case SDLK_PERIOD: return TM_KEY_NEXT_FRAME;
    case SDLK_LEFT: case SDLK_COMMA: return TM_KEY_PREV_FRAME;
    case SDLK_n: return TM_KEY_ADD_FRAME;
    case SDLK_d: return TM_KEY_DUP_FRAME;
    case SDLK_DELETE: return TM_KEY_DELETE_FRAME;
    case SDLK_SPACE: return TM_KEY_PLAY;
    case SDLK_e: return TM_KEY_ERASER;
    case SDLK_p: case SDLK_b: return TM_KEY_PEN;
    case SDLK_o: return TM_KEY_ONION;
    case SDLK_ESCAPE: return TM_KEY_ESCAPE;
    default: return 0;
    }
}

int tm_display_poll(tm_display_t *d, tm_event_t *evs, int max)
{
    SDL_Event e;
    int n = 0;
    while (n < max && SDL_PollEvent(&e)) {
        tm_event_t ev;
        memset(&ev, 0, sizeof ev);
        ev.time_ms = e.common.timestamp;
        ev.pressure = 1.0f;
        switch (e.type) {
        case SDL_QUIT: ev.type = TM_EV_QUIT; break;
        case SDL_WINDOWEVENT:
            if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED) {
                int w = e.window.data1, h = e.window.data2;
                if (w > TM_MAX_SCREEN_W) w = TM_MAX_SCREEN_W;
                if (h > TM_MAX_SCREEN_H) h = TM_MAX_SCREEN_H;
                if (w != d->w || h != d->h) {
                    SDL_Texture *t = SDL_CreateTexture(d->ren, SDL_PIXELFORMAT_RGB888,
                                                       SDL_TEXTUREACCESS_STREAMING, w, h);
                    if (t) { SDL_DestroyTexture(d->tex); d->tex = t; d->w = w; d->h = h; }
                }
                ev.type = TM_EV_RESIZE; ev.size.width = d->w; ev.size.height = d->h;
            } else if (e.window.event == SDL_WINDOWEVENT_EXPOSED) {
                ev.type = TM_EV_RESIZE; ev.size.width = d->w; ev.size.height = d->h;
            }
            break;
        case SDL_MOUSEBUTTONDOWN:
            if (e.button.which == SDL_TOUCH_MOUSEID || e.button.button != SDL_BUTTON_LEFT) break;
            d->mouse_down = 1;
            ev.type = TM_EV_PEN_DOWN; ev.tool = TM_DEVICE_TOOL_MOUSE; ev.x = (float)e.button.x; ev.y = (float)e.button.y;
            break;
        case SDL_MOUSEBUTTONUP:
            if (e.button.which == SDL_TOUCH_MOUSEID || e.button.button != SDL_BUTTON_LEFT || !d->mouse_down) break;
            d->mouse_down = 0;
            ev.type = TM_EV_PEN_UP; ev.tool = TM_DEVICE_TOOL_MOUSE; ev.x = (float)e.button.x; ev.y = (float)e.button.y;
            break;
        case SDL_MOUSEMOTION:
            if (e.motion.which == SDL_TOUCH_MOUSEID) break;
            ev.type = d->mouse_down ? TM_EV_PEN_MOVE : TM_EV_HOVER; ev.tool = TM_DEVICE_TOOL_MOUSE;
            ev.x = (float)e.motion.x; ev.y = (float)e.motion.y;
            break;
        case SDL_FINGERDOWN:
            if (d->finger_down) break;
            d->finger_down = 1; d->finger = e.tfinger.fingerId;
            ev.type = TM_EV_PEN_DOWN; ev.tool = TM_DEVICE_TOOL_TOUCH;
            ev.x = e.tfinger.x * (float)d->w; ev.y = e.tfinger.y * (float)d->h;
            break;
        case SDL_FINGERMOTION:
            if (!d->finger_down || e.tfinger.fingerId != d->finger) break;
            ev.type = TM_EV_PEN_MOVE; ev.tool = TM_DEVICE_TOOL_TOUCH;
            ev.x = e.tfinger.x * (float)d->w; ev.y = e.tfinger.y * (float)d->h;
            break;
        case SDL_FINGERUP:
            if (!d->finger_down || e.tfinger.fingerId != d->finger) break;
            d->finger_down = 0;
            ev.type = TM_EV_PEN_UP; ev.tool = TM_DEVICE_TOOL_TOUCH;
            ev.x = e.tfinger.x * (float)d->w; ev.y = e.tfinger.y * (float)d->h;
            break;
        case SDL_KEYDOWN:
            ev.key = key_of(e.key.keysym.sym, e.key.keysym.mod);
            if (ev.key) ev.type = TM_EV_KEY;
            break;
        default: break;
        }
        if (ev.type != TM_EV_NONE) evs[n++] = ev;
    }
    return n;
}

void tm_display_size(const tm_display_t *d, int *w, int *h) { *w = d->w; *h = d->h; }

int tm_display_present(tm_display_t *d, const uint32_t *fb, int stride, const tm_rect_t *rects, int n)
{
    if (n == 0) return 0;
    for (int i = 0; i < n; i++) {
        tm_rect_t r = tm_rect_intersect(rects[i], (tm_rect_t){ 0, 0, d->w, d->h });
        if (tm_rect_empty(r)) continue;
        SDL_Rect sr = { r.x, r.y, r.w, r.h };
        SDL_UpdateTexture(d->tex, &sr, fb + (size_t)r.y * stride + r.x, stride * 4);
    }
    /* The renderer's back buffer is undefined after a present: copy the
     * whole texture (it already holds every pixel). */
    SDL_RenderCopy(d->ren, d->tex, NULL, NULL);
    SDL_RenderPresent(d->ren);
    return 0;
}

void tm_display_wait_frame(tm_display_t *d, uint32_t frame_ms)
{
    (void)d;
    SDL_Delay(frame_ms);
}

void tm_display_close(tm_display_t *d)
{
    if (d->tex) SDL_DestroyTexture(d->tex);
    if (d->ren) SDL_DestroyRenderer(d->ren);
    if (d->win) SDL_DestroyWindow(d->win);
    SDL_Quit();
}

const char *tm_display_name(const tm_display_t *d) { return d->name; }

uint32_t tm_clock_ms(void) { return SDL_GetTicks(); }
