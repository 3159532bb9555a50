/* app_internal.h — what the files of the drawing station share inside
 * app/ui/: the palette, the two images the station draws into, and the
 * private functions each file offers the others (all take the one
 * tm_app_t).  Not for use outside app/ui/; the platform sees only app.h.
 *
 *   app.c          entry points: init, events, ticks; messages, playback
 *   layout.c       where things go; the buttons' states and actions, keys
 *   compose.c      dirty rectangles, the canvas cache, the screen's pixels
 *                  (with every overlay; the strip draws itself)
 *   layers.c       the layers the canvas cache is composed from: each
 *                  frame's ink as coverage, the shadow
 *   strip.c        the frame strip and its thumbnails
 *   pen.c          the pen: press, move and lift on buttons, strip, canvas
 *   skeleton_ui.c  the moving hint: skeleton marking, the rig, next frames
 *   hint_ui.c      the static hint: queued updates, the shadow, its window
 *   kiosk.c        the attract loop, visitors' archives, the operator panel
 *   save.c         the session file (autosave) and the "Save" export job
 *   motion_chooser.c  the Motion chooser: a tile per motion with a preview */
#ifndef TM_APP_INTERNAL_H
#define TM_APP_INTERNAL_H

#include "app.h"

/* ---- the palette ---------------------------------------------------------- */
#define COL_BG          0xe9e5ddu
#define COL_PAPER       0xffffffu
#define COL_INK         0x1b1b1fu
#define COL_ONION_PREV  0xd9453bu
#define COL_ONION_NEXT  0x2f7fd6u
#define COL_BUTTON      0xfbfaf7u
#define COL_BUTTON_ON   0x2f5f96u
#define COL_BUTTON_DOWN 0xc9d6e6u
#define COL_BORDER      0xa8a39au
#define COL_TEXT        0x26262bu
#define COL_TEXT_OFF    0xa5a29cu
#define COL_MSG_BG      0xfff3c4u
#define COL_BUTTON_OFF  0xdedad2u   /* disabled: flat, no raised face         */
#define COL_BUTTON_MUTED 0xb4c3d6u  /* disabled but on (the Pen during Play)   */
#define COL_BUSY        0xf2c14eu   /* working (Hint computing, Save exporting) */
#define COL_PROMPT      0x948f85u   /* the first-stroke prompt on the canvas   */
#define ONION_ALPHA     80u
#define COL_HINT        0x3f6fb0u

static inline tm_image_t app_fb_image(tm_app_t *app)
{
    return (tm_image_t){ app->px.fb, app->layout.w, app->layout.h, app->layout.w };
}

/* The composed canvas, in canvas pixels (layout.canvas's size). */
static inline tm_image_t app_cache_image(tm_app_t *app)
{
    return (tm_image_t){ app->px.cache, app->layout.canvas.w, app->layout.canvas.h, app->layout.canvas.w };
}

/* The colour of a bone in the Rig view and on the skeleton. */
static inline uint32_t app_bone_colour(int bone)
{
    static const uint32_t pal[] = { 0x7a5230u, 0x9a6b3fu, 0xb8863bu, 0xd0452fu, 0xe07b39u, 0xe8b23au,
                                    0x2f7fd6u, 0x4aa3dfu, 0x7cc4eau, 0x2e9e5bu, 0x57c27au, 0x97d99fu,
                                    0x8e44adu, 0xb072c8u, 0xd3a4e0u };
    return pal[(unsigned)bone % (sizeof pal / sizeof pal[0])];
}

/* ---- app.c ------------------------------------------------------------------ */
/* Says what went wrong with a document operation (nothing when it worked). */
void app_report(tm_app_t *app, tm_doc_status_t st);
/* The current frame or the frame order changed: canvas and strip redrawn. */
void app_frame_changed(tm_app_t *app);
void app_play_stop(tm_app_t *app);
/* A line for the operator's log (cfg.log), printf-style. */
void app_log(tm_app_t *app, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The sentence the message bar shows when no message is up (playback,
 * hints off), or NULL. */
const char *app_status_text(const tm_app_t *app);
int  app_doc_has_ink(const tm_app_t *app);     /* some frame has a stroke */
/* A finished export: the visitor's sentence (a number, no path) in msg,
 * the folder in the log. */
void app_export_saved(tm_app_t *app, const char *folder, char *msg, size_t len);

/* ---- compose.c ---------------------------------------------------------------- */
void app_dirty_add(tm_app_t *app, tm_rect_t r);     /* screen pixels */
/* The whole screen repainted from the caches (an overlay opened or
 * closed; tm_app_invalidate when the document itself was replaced). */
void app_screen_invalidate(tm_app_t *app);
void app_canvas_invalidate(tm_app_t *app);          /* re-compose the whole cache */
void app_canvas_dirty_doc(tm_app_t *app, const float *bb);  /* re-compose a doc box */
void app_strip_invalidate(tm_app_t *app);
void app_buttons_invalidate(tm_app_t *app);

/* ---- layers.c ------------------------------------------------------------------ */
void app_layers_flush(tm_app_t *app);               /* the document was replaced */
void app_shadow_stale(tm_app_t *app);               /* the hint image changed */
/* The layer of frame index, up to date (drawn now if it must be). */
const tm_layer_t *app_layer_get(tm_app_t *app, uint32_t index);
void app_layers_prepare(tm_app_t *app);             /* one idle slice per display frame */
/* The pen samples drawing strokes ids[from, n) costs (a stroke gone: 1),
 * the unit of every drawing budget. */
long app_strokes_cost(const tm_app_t *app, const tm_stroke_id_t *ids, uint32_t from, uint32_t n);
/* ---- layer_store.c -------------------------------------------------------------- */
void app_store_flush(tm_app_t *app);
/* 1: the store holds frame id at version and side (fresh) */
int app_store_fresh(const tm_app_t *app, tm_frame_id_t id, uint32_t version, int side);
/* Copies a fresh stored frame into L's planes; 0: not stored fresh. */
int app_store_load(const tm_app_t *app, tm_layer_t *L, tm_frame_id_t id, uint32_t version, int side);
/* Keeps complete layer L; 0: it does not fit (its older copy is dropped). */
int app_store_put(tm_app_t *app, const tm_layer_t *L);
int app_store_has(const tm_app_t *app, tm_frame_id_t id);   /* any version */
uint32_t app_store_live(const tm_app_t *app, uint32_t *frames);  /* bytes kept */
/* Composes cache pixels r: paper, onion skins, shadow and (with_ink) the
 * current frame's ink, as the state shows them. */
void app_canvas_layers(tm_app_t *app, tm_image_t *img, tm_rect_t r, int with_ink);

/* ---- layout.c ------------------------------------------------------------------- */
void app_buttons_update(tm_app_t *app);             /* enabled/toggled from the state */
void app_button_activate(tm_app_t *app, int id);
/* Why a button is disabled, as a sentence that says what to do (NULL when
 * there is nothing to say). */
const char *app_button_reason(const tm_app_t *app, int id);
void app_key_action(tm_app_t *app, int key);

/* ---- strip.c --------------------------------------------------------------------- */
void app_strip_scroll(tm_app_t *app);               /* keeps the current frame shown */
void app_strip_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip);
/* One idle slice: draws (at most one) missing or stale thumbnail of the
 * frames shown in the strip or near them; its cost off budget. */
void app_strip_prepare(tm_app_t *app, long *budget);
int  app_strip_hit(const tm_app_t *app, float x, float y);  /* frame index, or −1 */

/* ---- pen.c ---------------------------------------------------------------------- */
void app_pen_down(tm_app_t *app, const tm_event_t *ev);
void app_pen_move(tm_app_t *app, const tm_event_t *ev);
void app_pen_up(tm_app_t *app, const tm_event_t *ev);
void app_ring_update(tm_app_t *app, const tm_event_t *ev, int show);  /* the eraser ring */

/* ---- skeleton_ui.c ---------------------------------------------------------------- */
int  app_next_joint(const tm_app_t *app);         /* −1: all placed */
void app_mark_toggle(tm_app_t *app);
void app_mark_press(tm_app_t *app, tm_sample_t s);
void app_mark_drag(tm_app_t *app, tm_sample_t s);
void app_mark_release(tm_app_t *app);
/* The document's undo hook for skeleton edits (tm_doc_note_hook). */
void app_skeleton_note_swap(void *app, uint32_t frame_index, void *bytes, uint32_t n);
/* Overlays drawn by compose.c: the skeleton on the canvas, and the figure
 * naming the next joint (or the Fix rig prompt) in the side panel. */
void app_skeleton_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip);
void app_joint_figure_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip);
void app_fixrig_press(tm_app_t *app, tm_sample_t s);
void app_skeleton_guess(tm_app_t *app);
void app_rig_now(tm_app_t *app, int view);
void app_anim_next(tm_app_t *app, int n);

/* ---- hint_ui.c -------------------------------------------------------------------- */
void app_hint_request(tm_app_t *app, const float *bbox);  /* bbox: doc box changed, NULL: all */
void app_hint_work(tm_app_t *app);                  /* one slice per display frame */
/* The shadow under the strokes as blend alpha, side × side canvas pixels. */
void app_hint_shadow(tm_app_t *app, uint8_t *out, int side);

/* ---- kiosk.c -------------------------------------------------------------------- */
void app_kiosk_tick(tm_app_t *app);
void app_attract_end(tm_app_t *app);
tm_rect_t app_operator_rect(const tm_app_t *app, int i);
int  app_operator_press(tm_app_t *app, const tm_event_t *ev);  /* 1: the panel took it */

/* ---- save.c ------------------------------------------------------------------------ */
void app_save_now(tm_app_t *app);
void app_skeletons_to_io(tm_app_t *app);
void app_skeleton_watch(tm_app_t *app);   /* every tick: skeleton edits count as changes */
void app_skeletons_from_io(tm_app_t *app);
void app_export_begin(tm_app_t *app);
void app_export_check(tm_app_t *app);

/* ---- skeleton_ui.c: Guess skeleton in slices ------------------------------------ */
void app_guess_work(tm_app_t *app);                 /* one slice per display frame */

/* ---- kiosk.c: the operator's hold on the title ------------------------------------ */
tm_rect_t app_title_rect(const tm_app_t *app);
float app_operator_hold(const tm_app_t *app);       /* 0..1 of the hold, 0: none */

/* ---- motion_chooser.c ------------------------------------------------------------ */
void app_motion_name(const char *label, char *out, size_t size);  /* "walk-back" -> "Walk backwards" */
void app_chooser_prepare(tm_app_t *app);                        /* at start-up */
void app_chooser_open(tm_app_t *app);
int  app_chooser_press(tm_app_t *app, const tm_event_t *ev);  /* 1: the panel took the press */
void app_chooser_tick(tm_app_t *app);                          /* previews move              */
void app_chooser_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip);
tm_rect_t app_chooser_tile(const tm_app_t *app, int i);

#endif
