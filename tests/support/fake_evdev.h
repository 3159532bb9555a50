/* fake_evdev.h — emulated evdev devices, so the real libevdev read path
 * runs in tests on a machine without /dev/input or /dev/uinput (design §7).
 *
 * How: linking fake_evdev.o defines ioctl() and read() for the whole test
 * program; libevdev's calls land there first.  A fake device is a pipe (or
 * a FIFO node in a folder, for hotplug tests); any fd whose inode is a
 * fake's answers the EVIOCG* ioctls (EVIOCGVERSION, ID, NAME, PHYS, UNIQ,
 * PROP, BIT, ABS, KEY, LED, SND, SW, MTSLOTS, REP, GRAB, REVOKE, SCLOCKID)
 * from the device's evemu description and its CURRENT state, so libevdev's
 * SYN_DROPPED resync reads what a kernel would report.  Every other fd goes
 * to the real system calls.
 *
 * Writing behaves like the kernel's input core and evdev client buffer:
 * events a device does not have, and key/abs values that do not change,
 * are dropped; events are delivered a whole frame at a time at SYN_REPORT
 * (empty frames are not delivered), stamped with the clock the reader set
 * with EVIOCSCLOCKID; when the buffer (the pipe, 4 KiB by default, about
 * 170 events) would overflow, its contents are discarded and a SYN_DROPPED
 * is queued before the newest event.  A vanished fake answers read and
 * ioctl with ENODEV, as an unplugged device does.
 *
 * Recordings play "frame by frame": fake_evdev_play(f, t) writes the
 * recorded events up to recorded time t (ms after the first event) that
 * have not been written yet.  The vanish marker of evemu_write.h makes the
 * device vanish there.
 *
 * Limits: 32 fakes at once, 16 MT slots, single-threaded.  Writing never
 * allocates (the 10,000-event allocation test writes while counting);
 * creating and loading do.  Depends on libevemu (descriptions) and Linux
 * pipes; to be linked only into test programs. */
#ifndef TM_FAKE_EVDEV_H
#define TM_FAKE_EVDEV_H

#include <stdint.h>
#include <linux/input.h>
#include "evemu_write.h"

typedef struct fake_evdev fake_evdev_t;

/* A device from an evemu file; its events become the loaded recording. */
fake_evdev_t *fake_evdev_new_from_file(const char *evemu_path);
/* A device from a description (written and parsed back through libevemu). */
fake_evdev_t *fake_evdev_new_from_desc(const evemu_desc_t *d);
/* The Wacom-like pen of evemu_desc_pen(). */
fake_evdev_t *fake_evdev_new_pen(void);
void fake_evdev_free(fake_evdev_t *f);

/* A new fd on the device's reading side; the caller owns it (give it to
 * tm_evdev_add_fd, which closes it when the device goes away). */
int  fake_evdev_fd(fake_evdev_t *f);
/* Makes the device appear as a node at path (a FIFO), for tests that open
 * devices from a folder.  Returns 0 or -1. */
int  fake_evdev_create_node(fake_evdev_t *f, const char *path);
/* The kernel buffer size, in events (rounded up to a pipe page). */
int  fake_evdev_set_buffer(fake_evdev_t *f, int events);

/* Writes events with kernel semantics (see above).  Returns n, or -1 with
 * errno ENODEV once the device vanished. */
int  fake_evdev_write(fake_evdev_t *f, const struct input_event *evs, int n);
int  fake_evdev_emit(fake_evdev_t *f, unsigned type, unsigned code, int value);
/* Unplugs: reads and ioctls fail with ENODEV, poll() sees a hang-up. */
void fake_evdev_vanish(fake_evdev_t *f);
/* Plugs it back as a fresh device (state reset) at path, a new node
 * (unlink the old one first, as udev would); NULL path: a new pipe. */
int  fake_evdev_replug(fake_evdev_t *f, const char *path);
int  fake_evdev_vanished(const fake_evdev_t *f);

/* Buffer overflows emulated so far, and events discarded by them. */
long fake_evdev_overflows(const fake_evdev_t *f);
long fake_evdev_discarded(const fake_evdev_t *f);
/* The current kernel-side state. */
int  fake_evdev_abs_value(const fake_evdev_t *f, unsigned code);
int  fake_evdev_key_value(const fake_evdev_t *f, unsigned code);
const char *fake_evdev_name(const fake_evdev_t *f);

/* Recordings.  load replaces the loaded recording and rewinds; play writes
 * the not yet written events up to recorded time up_to_ms and returns how
 * many it wrote (it stops right after a vanish marker: replug to go on). */
int  fake_evdev_load_recording(fake_evdev_t *f, const char *evemu_path);
int  fake_evdev_play(fake_evdev_t *f, uint32_t up_to_ms);
int  fake_evdev_play_done(const fake_evdev_t *f);
uint32_t fake_evdev_play_duration(const fake_evdev_t *f);
/* load (when path is not the loaded one) and play, in one call. */
int  fake_evdev_write_recording(fake_evdev_t *f, const char *evemu_path, uint32_t up_to_ms);

#endif
