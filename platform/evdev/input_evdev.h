/* input_evdev.h — pens and touch screens read through libevdev (design §7).
 *
 * Opens every /dev/input/event* whose capabilities say pen (ABS_X + ABS_Y +
 * BTN_TOOL_PEN, or INPUT_PROP_DIRECT + BTN_TOUCH) or touch screen
 * (INPUT_PROP_DIRECT + ABS_MT_POSITION_X or BTN_TOUCH); keyboards, mice,
 * joysticks and touchpads are skipped.  Reads the libevdev way (style.md
 * §12): libevdev_next_event, and after SYN_DROPPED the resync loop with
 * LIBEVDEV_READ_FLAG_SYNC until -EAGAIN, fed into the same decoder.
 *
 * Unplug (read -ENODEV): the open stroke ends with a cancelled PEN_UP, the
 * device is closed and a TM_EV_DEVICE (removed) is emitted.  Hotplug: an
 * inotify watch on the folder (IN_CREATE | IN_ATTRIB — udev may set the
 * permissions after it creates the node) opens devices as they (re)appear
 * and emits TM_EV_DEVICE with TM_EVF_ADDED.  DEVICE events carry the slot
 * in key and the tool in tool.
 *
 * Pen and palm: while any pen is near the screen (a pen tool in
 * proximity) and for TM_EVDEV_PEN_HOLD_MS after it leaves, touch-screen
 * contacts are not passed on (a touch already drawing ends there); large
 * contacts are palms and never draw (pen_decode.h).  Whether fingers may
 * draw at all is the core's setting (tm_app_config_t.no_finger_drawing).
 *
 * Memory: tm_evdev_open allocates the context; opening a device allocates
 * (libevdev's context) and closing frees.  tm_evdev_poll allocates nothing
 * unless a device appears in that call: reading events never touches the
 * heap.  Limits: TM_MAX_INPUT_DEVICES devices at once.  Depends on libevdev
 * and Linux inotify. */
#ifndef TM_INPUT_EVDEV_H
#define TM_INPUT_EVDEV_H

#include "tm_config.h"

#include <stdint.h>
#include "tm_event.h"
#include "pen_decode.h"


#define TM_EVDEV_PEN_HOLD_MS 500u

typedef struct tm_evdev tm_evdev_t;

typedef struct {
    const char *dir;    /* "/dev/input"; NULL: no folder scan, no hotplug */
    tm_pen_map_t map;
} tm_evdev_config_t;

/* 0 even with no devices (and when the folder cannot be watched); -1 only
 * when out of memory.  Devices found at open are announced (TM_EV_DEVICE,
 * added) by the first poll. */
int  tm_evdev_open(tm_evdev_t **out, const tm_evdev_config_t *cfg);
/* Adopts an open evdev fd (tests, or a caller that opened it itself): the
 * backend sets O_NONBLOCK and closes it when the device goes away.  Returns
 * the slot (>= 0), -ENOTSUP when it is not a pen or touch screen (the fd is
 * then left open and not adopted), -ENOSPC when the slots are full, or
 * libevdev's negative errno. */
int  tm_evdev_add_fd(tm_evdev_t *in, int fd, const char *label);
/* Decoded events since the last call; at most max (keep max >= 4). */
int  tm_evdev_poll(tm_evdev_t *in, uint32_t now_ms, tm_event_t *evs, int max);
/* The fds to poll() for input: device fds and the inotify fd. */
int  tm_evdev_fds(const tm_evdev_t *in, int *fds, int max);
void tm_evdev_set_map(tm_evdev_t *in, const tm_pen_map_t *map);
/* Devices open now. */
int  tm_evdev_count(const tm_evdev_t *in);
/* Name of the device in a slot (NULL if the slot is empty). */
const char *tm_evdev_name(const tm_evdev_t *in, int slot);
/* SYN_DROPPED resyncs done so far, over all devices (statistics, tests). */
unsigned tm_evdev_resyncs(const tm_evdev_t *in);
void tm_evdev_close(tm_evdev_t *in);

#endif
