/* input_replay.h — an evemu recording played back as a live pen, for
 * `tracemove --replay FILE` and for headless tools and tests.
 *
 * The whole file is read and validated at open: the device description
 * (N:, I:, P:, B:, A: lines) by libevemu's own parser, the E: event lines
 * here, so a bad file is refused before anything plays.  Events then play
 * by their recorded time relative to the first poll, through the same
 * decoder as the libevdev backend (pen_decode.h).  The first poll also
 * emits TM_EV_DEVICE (added).
 *
 * Extensions to the evemu format (comment lines, so evemu tools ignore
 * them): a line starting with TM_REPLAY_VANISH_MARKER means "the device
 * vanished here" — the open stroke ends with a cancelled PEN_UP and a
 * TM_EV_DEVICE (removed) follows; the next event brings the device back.
 *
 * Limits: TM_REPLAY_MAX_BYTES per file, TM_REPLAY_MAX_EVENTS events, 49 days.
 * Memory: open allocates the event table once; poll never allocates.
 * Depends on libevemu (Debian libevemu-dev) and pen_decode.c. */
#ifndef TM_INPUT_REPLAY_H
#define TM_INPUT_REPLAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "tm_event.h"
#include "evdev/pen_decode.h"

#define TM_REPLAY_VANISH_MARKER "# tracemove: device vanished"

#ifndef TM_REPLAY_MAX_BYTES
#define TM_REPLAY_MAX_BYTES (64u << 20)
#endif
#ifndef TM_REPLAY_MAX_EVENTS
#define TM_REPLAY_MAX_EVENTS (4u << 20)
#endif

typedef struct tm_replay tm_replay_t;

/* Opens and validates a recording.  Returns 0, or -1 with one sentence in
 * err naming the file and the problem. */
int  tm_replay_open(tm_replay_t **out, const char *path, const tm_pen_map_t *map,
                    char *err, size_t errlen);
/* The same from an open stream (read to its end; not closed).  name is
 * what messages call the file. */
int  tm_replay_open_stream(tm_replay_t **out, FILE *fp, const char *name,
                           const tm_pen_map_t *map, char *err, size_t errlen);
/* Events whose recorded time is due at now_ms (the first call is time 0).
 * At most max events (keep max >= 4); the rest wait for the next call. */
int  tm_replay_poll(tm_replay_t *r, uint32_t now_ms, tm_event_t *evs, int max);
/* 1 when every event has been played. */
int  tm_replay_done(const tm_replay_t *r);
void tm_replay_set_map(tm_replay_t *r, const tm_pen_map_t *map);
/* Recorded events (without markers) and the time from first to last. */
int  tm_replay_event_count(const tm_replay_t *r);
uint32_t tm_replay_duration_ms(const tm_replay_t *r);
/* Recorded time of the next event not yet played (ms after the first;
 * UINT32_MAX when all are played): a reader that is not bound to a
 * wall clock skips the idle time up to it. */
uint32_t tm_replay_next_ms(const tm_replay_t *r);
/* The device name from the description. */
const char *tm_replay_name(const tm_replay_t *r);
void tm_replay_close(tm_replay_t *r);

#endif
