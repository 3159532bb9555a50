/* tm_event.h — the input events the platform hands to the core.
 *
 * Every input backend (libevdev pens and touch screens, SDL mouse and touch,
 * evemu replay) reduces what it reads to these few events, in screen pixels
 * of the app's framebuffer.  The core never sees a device. */
#ifndef TM_EVENT_H
#define TM_EVENT_H

#include <stdint.h>

typedef enum {
    TM_EV_NONE = 0,
    TM_EV_PEN_DOWN,     /* tip (or eraser, or mouse button) touches          */
    TM_EV_PEN_MOVE,     /* moves while down                                  */
    TM_EV_PEN_UP,       /* lifts; also sent when a device vanishes mid-stroke */
    TM_EV_HOVER,        /* moves while in proximity but not touching         */
    TM_EV_KEY,          /* a keyboard shortcut (optional: a kiosk has none)  */
    TM_EV_RESIZE,       /* the framebuffer changed size                      */
    TM_EV_QUIT,
    TM_EV_DEVICE        /* a pen device appeared (flags & TM_EVF_ADDED) or left */
} tm_event_type_t;

/* What touched the screen, as the device reports it.  (The tool the visitor
 * chose on screen, pen or eraser, is the core's tm_ui_tool_t.) */
typedef enum {
    TM_DEVICE_TOOL_PEN = 0,    /* the pen tip                                */
    TM_DEVICE_TOOL_ERASER,     /* the pen's eraser end (BTN_TOOL_RUBBER)     */
    TM_DEVICE_TOOL_MOUSE,
    TM_DEVICE_TOOL_TOUCH       /* a finger                                   */
} tm_device_tool_t;

enum {
    TM_EVF_HAS_PRESSURE = 1u << 0, /* pressure is measured, not assumed     */
    TM_EVF_CANCELLED    = 1u << 1, /* PEN_UP because the device went away   */
    TM_EVF_ADDED        = 1u << 2, /* DEVICE: appeared (else: removed)      */
    TM_EVF_BARREL1      = 1u << 3, /* first stylus button held             */
    TM_EVF_BARREL2      = 1u << 4
};

/* Key codes the core understands (a small, platform-neutral set). */
enum {
    TM_KEY_UNDO = 1, TM_KEY_REDO, TM_KEY_NEXT_FRAME, TM_KEY_PREV_FRAME,
    TM_KEY_ADD_FRAME, TM_KEY_DUP_FRAME, TM_KEY_DELETE_FRAME, TM_KEY_PLAY,
    TM_KEY_ERASER, TM_KEY_PEN, TM_KEY_ONION, TM_KEY_SAVE, TM_KEY_ESCAPE
};

typedef struct {
    uint8_t type;       /* tm_event_type_t                                   */
    uint8_t tool;       /* tm_device_tool_t                                  */
    uint16_t flags;     /* TM_EVF_*                                          */
    float x, y;         /* framebuffer pixels                                */
    float pressure;     /* 0..1 (1 when the device has no pressure)          */
    float tilt_x, tilt_y; /* degrees, 0 when unknown                         */
    uint32_t time_ms;   /* monotonic milliseconds                            */
    union {             /* what the type needs besides the pen state:        */
        int32_t key;    /* TM_EV_KEY: TM_KEY_*                               */
        int32_t device; /* TM_EV_DEVICE: the backend's index for the device  */
        struct { int32_t width, height; } size;  /* TM_EV_RESIZE: new framebuffer size */
    };
} tm_event_t;

#endif
