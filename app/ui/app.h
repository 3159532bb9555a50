/* app.h — the TraceMove core as the platform sees it: events in, a
 * framebuffer and its dirty rectangles out (style.md §1).
 *
 * The whole app is one tm_app_t: the caller provides it (static storage or
 * one allocation at start-up) and tm_app_init fills it; nothing allocates
 * after that.  One thread: the platform calls tm_app_event for each input
 * event, tm_app_tick once a display frame, then tm_app_render, and presents
 * the rectangles it returns.  tm_app_t's fields are grouped by concern, one
 * sub-struct each (layout, dirty, pen, ...); the files of app/ui/ that work
 * on them are listed in app_internal.h. */
#ifndef TM_APP_H
#define TM_APP_H

#include <stddef.h>
#include <stdint.h>

#include "motion/animate.h"
#include "motion/guess.h"
#include "doc/doc.h"
#include "doc/export.h"
#include "shadow/hintdb.h"
#include "draw/render.h"
#include "doc/session.h"
#include "shadow/static_hint.h"
#include "draw/text.h"
#include "tm_config.h"
#include "tm_event.h"
#include "tm_rect.h"

typedef enum {
    TM_BTN_PEN, TM_BTN_ERASER, TM_BTN_UNDO, TM_BTN_REDO, TM_BTN_ONION, TM_BTN_PLAY,
    TM_BTN_SAVE,
    TM_BTN_ADD, TM_BTN_DUP, TM_BTN_DEL, TM_BTN_PREV, TM_BTN_NEXT,
    /* the moving pose hint */
    TM_BTN_SKELETON, TM_BTN_GUESS, TM_BTN_MOTION, TM_BTN_TRAVEL, TM_BTN_RIG, TM_BTN_FIXRIG,
    TM_BTN_NEXTPOSE, TM_BTN_FILL,
    /* the static pose hint */
    TM_BTN_HINT, TM_BTN_SHOWHINT,
    TM_BTN_COUNT
} tm_button_id_t;

/* A button's looks, in this order of precedence: busy (working: Hint while
 * the shadow is computed, Save while exporting), disabled (a tap says why,
 * layout.c), on (toggled), off.  A disabled button that is on (the chosen
 * Pen during playback) has its own muted look. */
typedef struct {
    tm_rect_t r;
    const char *label;
    uint8_t enabled, toggled, pressed, busy;
} tm_button_t;

/* The tool chosen with the Pen and Eraser buttons.  The pen's eraser end
 * (TM_DEVICE_TOOL_ERASER in an event) erases whichever is chosen. */
typedef enum { TM_UI_TOOL_PEN = 0, TM_UI_TOOL_ERASER } tm_ui_tool_t;

/* What a pen press on the canvas does. */
typedef enum {
    TM_MODE_DRAW = 0,   /* draw or erase                                     */
    TM_MODE_MARK,       /* tap the joints in order, drag them to fix         */
    TM_MODE_FIXRIG      /* tap a stroke, then the bone it belongs to         */
} tm_mode_t;

/* What the press in progress started on. */
typedef enum {
    TM_PRESS_NONE = 0, TM_PRESS_DRAW, TM_PRESS_ERASE, TM_PRESS_BUTTON, TM_PRESS_STRIP, TM_PRESS_MARK,
    TM_PRESS_TITLE
} tm_press_t;

typedef struct {
    int width, height;          /* framebuffer size (≤ TM_MAX_SCREEN_*)       */
    const char *session_path;   /* NULL: no saving                           */
    const char *font_path, *font_bold_path;
    int kiosk;
    int autosave;               /* 1: save TM_AUTOSAVE_MS after each change  */
    const char *export_folder;  /* where "Save" writes GIF/PNG/SVG (NULL: off) */
    const char *db_path;        /* the hint database (NULL: none)            */
    int fill_frames;            /* frames "Fill" makes (0: 4)                */
    int hint_live;              /* 1: the static hint follows every stroke   */
    /* kiosk: after idle_ms without a touch the visitor's work is exported
     * (idle_export) and kept in archive_dir, recent animations play for
     * attract_ms each, and the next touch starts a fresh drawing */
    uint32_t idle_ms, attract_ms;
    int idle_export;
    const char *archive_dir;    /* NULL: beside the session file, visitors/  */
    int export_size;            /* exported pixels, square (0: 600)          */
    int no_finger_drawing;      /* 1: touches press buttons but never draw   */
    /* the operator's log (stderr in platform/main.c; NULL: none): file
     * paths and details a visitor does not need to read */
    void (*log)(void *ctx, const char *line);
    void *log_ctx;
    int fps;                    /* frame rate of a new animation (0: TM_DEFAULT_FPS) */
    int shadow_strength;        /* the shadow's strongest lines, percent (0: the engine's default) */
    int cpu_crc32;              /* 1: the CPU has the ARMv8 CRC32 instructions (the platform asks) */
} tm_app_config_t;

typedef struct {
    tm_frame_id_t id;
    uint32_t version;
    uint32_t n;                 /* the strokes drawn: how many, which         */
    tm_stroke_id_t ids[TM_MAX_FRAME_STROKES];
    int n_frames_seen;          /* thumbnail of a frame is stale if order changed */
    uint32_t px[TM_THUMB_SIZE * TM_THUMB_SIZE];
} tm_thumb_t;

#define TM_THUMB_CACHE 48

/* Where everything is on screen (layout.c). */
typedef struct {
    int w, h;                   /* framebuffer size                           */
    float ui;                   /* layout scale: 1.0 at 800 px tall           */
    tm_rect_t canvas;           /* the square drawing area on screen          */
    tm_rect_t strip, message_bar, title;
    tm_rect_t strip_label;      /* "Frame 3 of 8"                             */
    int strip_thumbs_x;         /* where the thumbnails start                 */
    int strip_first;            /* first frame shown in the strip             */
    tm_rect_t figure_box;       /* the small figure that names the next joint */
    tm_rect_t hint_box;         /* the static hint's side window              */
    tm_xform_t to_screen;       /* doc → framebuffer                          */
    tm_xform_t to_cache;        /* doc → canvas cache                         */
    tm_button_t buttons[TM_BTN_COUNT];
} tm_app_layout_t;

/* What must be redrawn (compose.c). */
typedef struct {
    tm_rect_t rects[TM_MAX_DIRTY];  /* screen rectangles for the next render */
    int n;
    int canvas_stale;           /* re-compose the whole canvas cache          */
    tm_rect_t canvas;           /* or just this part of it (cache pixels)     */
    int strip_stale;
} tm_app_dirty_t;

/* The pen and the tools (pen.c). */
typedef struct {
    tm_ui_tool_t tool;
    int onion;                  /* onion skins shown                          */
    tm_mode_t mode;
    int down;                   /* the pen touches; press says what it started */
    tm_press_t press;
    int press_button;
    tm_event_t last;
    int hover_valid;
    float hover_x, hover_y;     /* eraser ring                                */
    tm_rect_t ring_drawn;
    int devices_lost;           /* pens unplugged and not back yet            */
} tm_app_pen_t;

typedef struct {
    int playing;
    uint32_t next_ms;
    uint32_t return_frame;      /* frame to go back to when playback stops    */
} tm_app_playback_t;

/* The Motion chooser (motion_chooser.c): open, when its previews started,
 * and the clip and view each tile previews. */
typedef struct {
    int open;
    uint32_t t0;
    uint32_t step;              /* preview step last drawn                    */
    int shown;
    int clip[TM_ANIMATE_MAX_LABELS], view[TM_ANIMATE_MAX_LABELS];
} tm_app_chooser_t;

/* The moving hint: skeletons, the rig, the next frames (skeleton_ui.c). */
/* A frame's skeleton as an undo step saves it (tm_doc_note_push). */
typedef struct {
    tm_sketch_skeleton_t skel;
    uint8_t guessed[TM_JOINT_COUNT];
} tm_app_skel_note_t;

typedef struct {
    tm_animate_t anim;
    int drag_joint;             /* joint being dragged (−1: none)             */
    /* a press while marking (skeleton_ui.c): where it began and where the
     * pen is (document units), whether the joint has left the pen tip for
     * its place above it, the skeleton before the press (one undo step at
     * release when the press changed it) */
    float press_at[2], pen_at[2];
    int lifted;
    tm_app_skel_note_t before;
    int rig_view;               /* strokes coloured by bone                   */
    int fix_stroke;             /* FIXRIG: chosen stroke position (−1: none)  */
    char motion_label[64], fill_label[32];
    tm_app_chooser_t chooser;
    /* Guess skeleton runs in slices (skeleton_ui.c): on this frame, at
     * this version of it; guessed[j]: joint j came from the prior */
    tm_guess_t guess;
    int guess_pending;
    tm_frame_id_t guess_frame;
    uint32_t guess_version;
    uint8_t guessed[TM_JOINT_COUNT];
    int marking;                /* misread poses still being marked (idle)   */
    int fitting;                /* the blend of predictors still being fitted
                                 * (idle, after the database checks)         */
} tm_app_moving_t;

/* The static pose hint: the engine works in slices between frames. */
typedef struct {
    tm_static_hint_t engine;
    int ready;                  /* the engine opened on the database          */
    int wanted;                 /* an update is queued or running             */
    int show;                   /* the shadow is drawn under the strokes      */
    int have;                   /* a finished hint exists                     */
    uint32_t frame_version;     /* the frame version the query image shows    */
    tm_frame_id_t frame;
    uint8_t query[TM_STATIC_HINT_PIXELS];
    uint8_t px[TM_STATIC_HINT_PIXELS]; /* the last finished hint (side window)      */
} tm_app_static_hint_t;

/* The kiosk: the attract loop, the visitors' archives, the operator panel
 * (kiosk.c). */
typedef struct {
    uint32_t last_input_ms;
    int attract;                /* the attract loop is playing                */
    uint32_t attract_until;
    int attract_pick;           /* which archive plays (0 = newest)           */
    char archives[8][TM_PATH_MAX + 64];  /* the newest visitors' sessions, a ring */
    int n_archives, archive_head;
    uint32_t title_down_ms;     /* operator gesture: a long press on the title */
    int operator_panel;
    int started;                /* the first tick's clean-up and archive scan are done */
} tm_app_kiosk_t;

/* "Save" exports in a child process (save.c). */
typedef struct {
    tm_export_job_t job;
    int running;
} tm_app_export_t;

/* The session file: what was saved and when the document last changed. */
typedef struct {
    uint32_t saved_changes;
    uint32_t last_change_ms, last_seen_changes;
    /* the current frame's skeleton as last seen (save.c): an edit of it
     * that did not count as a change still reaches the session */
    tm_frame_id_t skel_frame;
    uint32_t skel_hash;
} tm_app_save_t;

typedef struct {
    char text[1024];            /* the sentence in the message bar            */
    uint32_t until;             /* 0: the next tick starts its time           */
    char no_db[480];            /* why hints are off (empty: they are on)     */
    uint32_t saves;             /* animations saved since start-up            */
} tm_app_message_t;

/* What the last render showed of the parts whose looks follow the state
 * rather than an edit (compose.c compares and repaints what changed). */
typedef struct {
    uint32_t panel;             /* the side panel: figure, rig prompt, hint window */
    uint32_t canvas;            /* the canvas overlays: skeleton, first-stroke prompt */
    char bar[64];               /* the status line in the message bar        */
} tm_app_shown_t;

/* One frame's ink as coverage at canvas resolution (layers.c): the
 * strokes' masks folded in frame order ("over": c + a − c·a/255), once at
 * full strength (the current frame's ink) and once at the onion skin's
 * alpha.  ids and rects are the strokes it was drawn from, so a changed
 * frame redraws only where its stroke list changed. */
typedef struct {
    tm_frame_id_t id;           /* 0: empty slot                              */
    uint32_t version;           /* the frame version the list was taken at    */
    int side;                   /* canvas side it was drawn at                */
    uint32_t n, built;          /* strokes listed; folded in so far           */
    uint32_t used;              /* least recently used goes                   */
    tm_stroke_id_t ids[TM_MAX_FRAME_STROKES];
    tm_rect_t rects[TM_MAX_FRAME_STROKES];   /* canvas pixels                  */
    uint8_t ink[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
    uint8_t onion[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
} tm_layer_t;

/* One frame's layer kept in the coverage store (layer_store.c): run-length
 * rows of its two planes at off in the store's bytes. */
typedef struct {
    tm_frame_id_t id;           /* 0: empty                                   */
    uint32_t version;           /* the frame version it was taken at          */
    int side;                   /* canvas side                                */
    uint32_t off, len;          /* bytes in tm_app_pixels_t.store_bytes       */
} tm_store_entry_t;

/* The screen's pixels and the caches behind them (drawn before they are
 * read; tm_app_init leaves them alone). */
typedef struct {
    uint32_t fb[TM_MAX_SCREEN_W * TM_MAX_SCREEN_H];
    uint8_t mask[TM_MAX_SCREEN_W * TM_MAX_SCREEN_H];
    uint32_t cache[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];   /* composed canvas   */
    uint8_t cache_mask[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
    tm_thumb_t thumbs[TM_THUMB_CACHE];
    uint32_t thumb_clock;
    int thumb_late;             /* a shown thumbnail waits for an idle frame  */
    int input_frame;            /* input came since the last tick: no idle slice */
    uint32_t ink_paper[256];    /* ink over paper at each coverage           */
    long now_budget;            /* pen samples this render may still draw
                                   beyond the current frame's ink            */
    unsigned onion_late;        /* bit 0 previous, bit 1 next: an onion
                                   neighbour left out of the canvas shown    */
    tm_layer_t layers[TM_CANVAS_LAYERS];
    uint32_t layer_clock;
    /* every frame's layer, compact (layer_store.c), by frame slot;
     * store_top: bytes written (live and dropped); store_full: a frame
     * did not fit, frames not yet kept are not added; store_cap: bytes
     * the store may use, 0 or more than the pool: all of it (tests lower
     * it to see a full store) */
    tm_store_entry_t store[TM_FRAME_SLOTS];
    uint32_t store_top, store_cap;
    int store_full;
    uint8_t store_bytes[TM_LAYER_STORE_BYTES];
    /* the static hint's shadow at canvas resolution, as blend alpha;
     * shadow_side 0: to be drawn again */
    uint8_t shadow[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
    int shadow_side;
    /* layers.c scratch, kept clear: the 16-pixel tiles a layer edit
     * redraws, and the strokes of the frame's list by slot */
    uint8_t tiles[((TM_MAX_SCREEN_H + 15) / 16) * ((TM_MAX_SCREEN_H + 15) / 16)];
    uint32_t diff_pos[TM_MAX_STROKES];
    tm_stroke_id_t diff_ids[TM_MAX_STROKES];
    /* layers.c: the tiles a stroke appended to a layer was folded into, as
     * they were before it (both planes, 512 bytes a tile, in tile order;
     * under_on: which tiles), so its undo puts them back.  under_frame 0:
     * none; valid while the layer is at under_version. */
    tm_frame_id_t under_frame;
    uint32_t under_version;
    tm_stroke_id_t under_stroke;
    int under_side;
    uint8_t under_on[((TM_MAX_SCREEN_H + 15) / 16) * ((TM_MAX_SCREEN_H + 15) / 16)];
    uint8_t under_px[((TM_MAX_SCREEN_H + 15) / 16) * ((TM_MAX_SCREEN_H + 15) / 16) * 512];
} tm_app_pixels_t;

typedef struct {
    tm_app_config_t cfg;
    tm_doc_t doc;
    tm_text_t text;
    tm_session_scratch_t io;
    tm_db_t db;                 /* the hint database, both hints read it      */
    int db_ok;
    int db_checking;            /* its sections are being checked in idle slices */
    uint32_t db_slices;         /* idle slices those checks have taken        */

    tm_app_layout_t layout;
    tm_app_dirty_t dirty;
    tm_app_pen_t pen;
    tm_app_playback_t play;
    tm_app_moving_t moving;
    tm_app_static_hint_t hint;
    tm_app_kiosk_t kiosk;
    tm_app_export_t export;
    tm_app_save_t save;
    tm_app_message_t msg;
    tm_app_shown_t shown;

    uint32_t now;
    int quit;
    uint64_t frames_rendered;

    tm_app_pixels_t px;
} tm_app_t;

int  tm_app_init(tm_app_t *app, const tm_app_config_t *cfg, char *err, size_t errlen);
void tm_app_event(tm_app_t *app, const tm_event_t *ev);
void tm_app_tick(tm_app_t *app, uint32_t now_ms);
/* Redraws what changed; returns the number of rectangles to present. */
int  tm_app_render(tm_app_t *app, tm_rect_t *rects, int max);
/* Saves now if anything changed (on exit). */
void tm_app_shutdown(tm_app_t *app);
/* Shows a sentence in the message bar for a while. */
void tm_app_say(tm_app_t *app, const char *sentence);
void tm_app_resize(tm_app_t *app, int w, int h);
void tm_app_invalidate(tm_app_t *app);      /* redraw everything */

static inline const uint32_t *tm_app_framebuffer(const tm_app_t *app, int *w, int *h)
{ *w = app->layout.w; *h = app->layout.h; return app->px.fb; }

#endif
