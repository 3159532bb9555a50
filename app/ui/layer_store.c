/* layer_store.c — every frame's layer kept compact, so that a frame whose
 * layer has left the pool (layers.c) is copied back instead of drawn from
 * its strokes.
 *
 * A frame is kept as run-length rows of its two planes: per canvas row a
 * 16-bit run count, then per run its first pixel and length (16 bits
 * each), the ink bytes and the onion bytes.  The onion plane is zero
 * wherever the ink plane is (a fold raises ink wherever its mask is not
 * zero), so the runs follow the ink; zero gaps of up to RUN_GAP pixels are
 * kept inside a run.  Entries are indexed by frame slot and live in one
 * byte pool of TM_LAYER_STORE_BYTES, written one after the other; a
 * frame kept again drops its older bytes, and the pool is compacted when
 * the end is reached.  When a frame does not fit even so, it is not kept
 * (store_full: frames not kept yet are not added; the canvas draws them
 * from their strokes).  A copy is exact: the planes come back byte for
 * byte.  No allocation. */
#include "app_internal.h"

#include <string.h>

#define RUN_GAP 4

static tm_store_entry_t *entry(tm_app_t *app, tm_frame_id_t id)
{
    return &app->px.store[(id & 0xffffu) % TM_FRAME_SLOTS];
}

static const tm_store_entry_t *entry_c(const tm_app_t *app, tm_frame_id_t id)
{
    return &app->px.store[(id & 0xffffu) % TM_FRAME_SLOTS];
}

void app_store_flush(tm_app_t *app)
{
    for (int i = 0; i < TM_FRAME_SLOTS; i++) app->px.store[i].id = 0;
    app->px.store_top = 0;
    app->px.store_full = 0;
}

uint32_t app_store_live(const tm_app_t *app, uint32_t *frames)
{
    uint32_t bytes = 0, n = 0;
    for (int i = 0; i < TM_FRAME_SLOTS; i++)
        if (app->px.store[i].id) { bytes += app->px.store[i].len; n++; }
    if (frames) *frames = n;
    return bytes;
}

int app_store_has(const tm_app_t *app, tm_frame_id_t id) { return entry_c(app, id)->id == id; }

int app_store_fresh(const tm_app_t *app, tm_frame_id_t id, uint32_t version, int side)
{
    const tm_store_entry_t *e = entry_c(app, id);
    return e->id == id && e->version == version && e->side == side;
}

static void put16(uint8_t *p, unsigned v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static unsigned get16(const uint8_t *p) { return (unsigned)p[0] | (unsigned)p[1] << 8; }

/* The layer's runs into dst; their length, or 0 when room is too small. */
static uint32_t encode(const tm_layer_t *L, uint8_t *dst, uint32_t room)
{
    int side = L->side;
    uint32_t o = 0;
    for (int y = 0; y < side; y++) {
        const uint8_t *ink = L->ink + (size_t)y * (size_t)side, *on = L->onion + (size_t)y * (size_t)side;
        if (o + 2 > room) return 0;
        uint32_t head = o;
        unsigned runs = 0;
        o += 2;
        int x = 0;
        for (;;) {
            while (x + 8 <= side) {
                uint64_t w;
                memcpy(&w, ink + x, 8);
                if (w) break;
                x += 8;
            }
            while (x < side && !ink[x]) x++;
            if (x >= side) break;
            int x0 = x, end = x + 1;
            for (x++; x < side && x - end < RUN_GAP; x++)
                if (ink[x]) end = x + 1;
            uint32_t len = (uint32_t)(end - x0);
            if (o + 4 + 2 * len > room) return 0;
            put16(dst + o, (unsigned)x0);
            put16(dst + o + 2, len);
            memcpy(dst + o + 4, ink + x0, len);
            memcpy(dst + o + 4 + len, on + x0, len);
            o += 4 + 2 * len;
            runs++;
            x = end;
        }
        put16(dst + head, runs);
    }
    return o;
}

int app_store_load(const tm_app_t *app, tm_layer_t *L, tm_frame_id_t id, uint32_t version, int side)
{
    if (!app_store_fresh(app, id, version, side)) return 0;
    const uint8_t *p = app->px.store_bytes + entry_c(app, id)->off;
    memset(L->ink, 0, (size_t)side * (size_t)side);
    memset(L->onion, 0, (size_t)side * (size_t)side);
    for (int y = 0; y < side; y++) {
        unsigned runs = get16(p);
        p += 2;
        uint8_t *ink = L->ink + (size_t)y * (size_t)side, *on = L->onion + (size_t)y * (size_t)side;
        for (unsigned r = 0; r < runs; r++) {
            unsigned x = get16(p), len = get16(p + 2);
            memcpy(ink + x, p + 4, len);
            memcpy(on + x, p + 4 + len, len);
            p += 4 + 2 * len;
        }
    }
    return 1;
}

/* Moves the kept frames down to the start of the pool, in pool order. */
static void compact(tm_app_t *app)
{
    uint32_t to = 0, from = 0;
    for (;;) {
        tm_store_entry_t *next = NULL;
        for (int i = 0; i < TM_FRAME_SLOTS; i++) {
            tm_store_entry_t *e = &app->px.store[i];
            if (e->id && e->off >= from && (!next || e->off < next->off)) next = e;
        }
        if (!next) break;
        from = next->off + next->len;
        if (next->off != to) memmove(app->px.store_bytes + to, app->px.store_bytes + next->off, next->len);
        next->off = to;
        to += next->len;
        if (!next->len) from++;   /* an empty entry: step past it */
    }
    app->px.store_top = to;
}

int app_store_put(tm_app_t *app, const tm_layer_t *L)
{
    tm_store_entry_t *e = entry(app, L->id);
    e->id = 0;   /* its older bytes (or another frame's of the slot) go */
    uint32_t cap = app->px.store_cap && app->px.store_cap < TM_LAYER_STORE_BYTES ? app->px.store_cap
                                                                                   : TM_LAYER_STORE_BYTES;
    for (int pass = 0; pass < 2; pass++) {
        uint32_t room = app->px.store_top < cap ? cap - app->px.store_top : 0;
        uint32_t len = encode(L, app->px.store_bytes + app->px.store_top, room);
        if (len || !L->side) {
            *e = (tm_store_entry_t){ L->id, L->version, L->side, app->px.store_top, len };
            app->px.store_top += len;
            return 1;
        }
        if (pass == 0) compact(app);
    }
    app->px.store_full = 1;
    return 0;
}
