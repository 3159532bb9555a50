/* text.h — labels through FreeType, rendered once into a glyph atlas at
 * start-up (FreeType allocates; nothing does after init).
 *
 * Two faces (regular, bold) at four pixel sizes; printable ASCII plus the
 * handful of symbols the buttons use.  Drawing is a blend of the atlas
 * coverage into an XRGB8888 image, clipped. */
#ifndef TM_TEXT_H
#define TM_TEXT_H

#include <stddef.h>
#include <stdint.h>
#include "tm_config.h"
#include "tm_rect.h"

/* At scale_px 20 (an 800-pixel-tall screen): SMALL 14 px, LABEL 20 px bold
 * (buttons), TITLE 26 px bold, PROMPT 22 px (prompts and banners a visitor
 * reads from arm's length). */
enum { TM_FONT_SMALL = 0, TM_FONT_LABEL, TM_FONT_TITLE, TM_FONT_PROMPT, TM_FONT_COUNT };

#define TM_TEXT_FIRST 32
#define TM_TEXT_LAST 126
#define TM_TEXT_EXTRA 7           /* ◀ ▶ ■ ● — … · after the ASCII glyphs */
#define TM_TEXT_GLYPHS (TM_TEXT_LAST - TM_TEXT_FIRST + 1 + TM_TEXT_EXTRA)

typedef struct {
    uint16_t ax, ay, w, h;        /* place in the atlas */
    int16_t left, top, advance;   /* bearing from the pen position, advance */
} tm_glyph_t;

typedef struct {
    tm_glyph_t glyphs[TM_FONT_COUNT][TM_TEXT_GLYPHS];
    int ascent[TM_FONT_COUNT], height[TM_FONT_COUNT];
    uint8_t atlas[TM_GLYPH_ATLAS_H][TM_GLYPH_ATLAS_W];
    int ready;
} tm_text_t;

/* Loads the fonts and fills the atlas.  Returns 0, or -1 with a sentence in
 * err (the app then runs with text drawn as plain boxes). */
int tm_text_init(tm_text_t *t, const char *regular_path, const char *bold_path,
                 int scale_px, char *err, size_t errlen);
/* Width in pixels of a UTF-8 string. */
int tm_text_width(const tm_text_t *t, int font, const char *s);
/* Draws at baseline-left (x, y) into px (stride in pixels), clipped. */
void tm_text_draw(const tm_text_t *t, int font, const char *s, int x, int y,
                  uint32_t color, uint32_t *px, int stride, tm_rect_t clip);
/* Draws centred in box. */
void tm_text_draw_centred(const tm_text_t *t, int font, const char *s, tm_rect_t box,
                          uint32_t color, uint32_t *px, int stride, tm_rect_t clip);

/* Draws s word-wrapped into box, lines centred, the block centred
 * vertically; returns the number of lines. */
int tm_text_draw_wrapped(const tm_text_t *t, int font, const char *s, tm_rect_t box,
                         uint32_t color, uint32_t *px, int stride, tm_rect_t clip);

#endif
