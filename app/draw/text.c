/* text.c — see text.h. */
#include "text.h"

#include <stdio.h>
#include <string.h>

#include <ft2build.h>
#include FT_FREETYPE_H

/* Beyond ASCII, the symbols the station's labels and sentences use: the
 * arrows and stop square of the buttons, the dot of the skeleton, the dash,
 * ellipsis and middle dot of its messages.  Anything else shows as '?'. */
static const uint32_t extra_codes[TM_TEXT_EXTRA] = { 0x25C0, 0x25B6, 0x25A0, 0x25CF, 0x2014, 0x2026, 0x00B7 };

static int glyph_index_of(uint32_t cp)
{
    if (cp >= TM_TEXT_FIRST && cp <= TM_TEXT_LAST) return (int)(cp - TM_TEXT_FIRST);
    for (int i = 0; i < TM_TEXT_EXTRA; i++)
        if (extra_codes[i] == cp) return TM_TEXT_LAST - TM_TEXT_FIRST + 1 + i;
    return '?' - TM_TEXT_FIRST;
}

/* Decodes one UTF-8 code point; invalid bytes read as '?'. */
static uint32_t utf8_next(const char **ps)
{
    const unsigned char *s = (const unsigned char *)*ps;
    uint32_t cp = '?';
    int len = 1;
    if (s[0] < 0x80) cp = s[0];
    else if ((s[0] & 0xe0) == 0xc0 && (s[1] & 0xc0) == 0x80) { cp = ((s[0] & 0x1fu) << 6) | (s[1] & 0x3fu); len = 2; }
    else if ((s[0] & 0xf0) == 0xe0 && (s[1] & 0xc0) == 0x80 && (s[2] & 0xc0) == 0x80) {
        cp = ((s[0] & 0x0fu) << 12) | ((s[1] & 0x3fu) << 6) | (s[2] & 0x3fu); len = 3;
    }
    *ps += len;
    return cp;
}

int tm_text_init(tm_text_t *t, const char *regular_path, const char *bold_path,
                 int scale_px, char *err, size_t errlen)
{
    FT_Library lib;
    FT_Face faces[2] = { 0, 0 };
    memset(t, 0, sizeof *t);
    if (FT_Init_FreeType(&lib)) {
        snprintf(err, errlen, "FreeType could not start; labels are drawn without text.");
        return -1;
    }
    const char *paths[2] = { regular_path, bold_path };
    for (int i = 0; i < 2; i++)
        if (FT_New_Face(lib, paths[i], 0, &faces[i])) {
            snprintf(err, errlen, "The font %s could not be read (install fonts-dejavu-core); labels are drawn without text.", paths[i]);
            if (faces[0]) FT_Done_Face(faces[0]);
            FT_Done_FreeType(lib);
            return -1;
        }
    const int sizes[TM_FONT_COUNT] = { scale_px * 14 / 20, scale_px, scale_px * 26 / 20, scale_px * 22 / 20 };
    const int face_of[TM_FONT_COUNT] = { 0, 1, 1, 0 };
    int ax = 1, ay = 1, row_h = 0, rc = 0;
    for (int f = 0; f < TM_FONT_COUNT && rc == 0; f++) {
        FT_Face face = faces[face_of[f]];
        FT_Set_Pixel_Sizes(face, 0, (FT_UInt)sizes[f]);
        t->ascent[f] = (int)(face->size->metrics.ascender >> 6);
        t->height[f] = (int)(face->size->metrics.height >> 6);
        for (int g = 0; g < TM_TEXT_GLYPHS; g++) {
            uint32_t cp = g <= TM_TEXT_LAST - TM_TEXT_FIRST ? (uint32_t)(g + TM_TEXT_FIRST)
                                                            : extra_codes[g - (TM_TEXT_LAST - TM_TEXT_FIRST + 1)];
            if (FT_Load_Char(face, cp, FT_LOAD_RENDER | FT_LOAD_TARGET_NORMAL)) continue;
            FT_Bitmap *bm = &face->glyph->bitmap;
            int w = (int)bm->width, h = (int)bm->rows;
            if (ax + w + 1 > TM_GLYPH_ATLAS_W) { ax = 1; ay += row_h + 1; row_h = 0; }
            if (ay + h + 1 > TM_GLYPH_ATLAS_H) {
                snprintf(err, errlen, "The glyph atlas is too small for text at %d px.", scale_px);
                rc = -1;
                break;
            }
            for (int y = 0; y < h; y++)
                memcpy(&t->atlas[ay + y][ax], bm->buffer + y * bm->pitch, (size_t)w);
            tm_glyph_t *gl = &t->glyphs[f][g];
            gl->ax = (uint16_t)ax; gl->ay = (uint16_t)ay; gl->w = (uint16_t)w; gl->h = (uint16_t)h;
            gl->left = (int16_t)face->glyph->bitmap_left;
            gl->top = (int16_t)face->glyph->bitmap_top;
            gl->advance = (int16_t)(face->glyph->advance.x >> 6);
            ax += w + 1;
            if (h > row_h) row_h = h;
        }
    }
    FT_Done_Face(faces[0]);
    FT_Done_Face(faces[1]);
    FT_Done_FreeType(lib);
    t->ready = rc == 0;
    return rc;
}

int tm_text_width(const tm_text_t *t, int font, const char *s)
{
    int w = 0;
    if (!t->ready) return (int)strlen(s) * 8;
    while (*s) w += t->glyphs[font][glyph_index_of(utf8_next(&s))].advance;
    return w;
}

static uint32_t blend(uint32_t dst, uint32_t src, unsigned a)
{
    unsigned ia = 255 - a;
    unsigned r = (((src >> 16) & 255) * a + ((dst >> 16) & 255) * ia + 127) / 255;
    unsigned g = (((src >> 8) & 255) * a + ((dst >> 8) & 255) * ia + 127) / 255;
    unsigned b = ((src & 255) * a + (dst & 255) * ia + 127) / 255;
    return (r << 16) | (g << 8) | b;
}

void tm_text_draw(const tm_text_t *t, int font, const char *s, int x, int y,
                  uint32_t color, uint32_t *px, int stride, tm_rect_t clip)
{
    if (!t->ready) return;
    while (*s) {
        const tm_glyph_t *g = &t->glyphs[font][glyph_index_of(utf8_next(&s))];
        int gx = x + g->left, gy = y - g->top;
        /* the glyph's box cut to the clip first */
        int j0 = clip.y - gy > 0 ? clip.y - gy : 0, j1 = clip.y + clip.h - gy < g->h ? clip.y + clip.h - gy : g->h;
        int i0 = clip.x - gx > 0 ? clip.x - gx : 0, i1 = clip.x + clip.w - gx < g->w ? clip.x + clip.w - gx : g->w;
        for (int j = j0; j < j1; j++) {
            const uint8_t *src = &t->atlas[g->ay + j][g->ax];
            uint32_t *dst = px + (gy + j) * stride + gx;
            for (int i = i0; i < i1; i++) {
                unsigned a = src[i];
                if (a) dst[i] = blend(dst[i], color, a);
            }
        }
        x += g->advance;
    }
}

void tm_text_draw_centred(const tm_text_t *t, int font, const char *s, tm_rect_t box,
                          uint32_t color, uint32_t *px, int stride, tm_rect_t clip)
{
    int w = tm_text_width(t, font, s);
    int asc = t->ready ? t->ascent[font] : 12;
    int h = t->ready ? t->height[font] : 14;
    int x = box.x + (box.w - w) / 2;
    int y = box.y + (box.h - h) / 2 + asc;
    tm_text_draw(t, font, s, x, y, color, px, stride, tm_rect_intersect(clip, box));
}

/* Width of the first n bytes of s. */
static int width_n(const tm_text_t *t, int font, const char *s, size_t n)
{
    char line[512];
    if (n >= sizeof line) n = sizeof line - 1;
    memcpy(line, s, n);
    line[n] = 0;
    return tm_text_width(t, font, line);
}

int tm_text_draw_wrapped(const tm_text_t *t, int font, const char *s, tm_rect_t box,
                         uint32_t color, uint32_t *px, int stride, tm_rect_t clip)
{
    /* Break into lines at spaces so each fits box.w; at most 4 lines. */
    const char *starts[4];
    size_t lens[4];
    int n = 0;
    while (*s && n < 4) {
        while (*s == ' ') s++;
        size_t best = 0, i = 0;
        for (;;) {
            while (s[i] && s[i] != ' ') i++;
            if (best && width_n(t, font, s, i) > box.w - 8) break;
            best = i;
            if (!s[i]) break;
            i++;
        }
        if (!best) break;
        starts[n] = s;
        lens[n] = best;
        n++;
        s += best;
    }
    int lh = t->ready ? t->height[font] : 14, asc = t->ready ? t->ascent[font] : 12;
    int y = box.y + (box.h - n * lh) / 2 + asc;
    tm_rect_t c = tm_rect_intersect(clip, box);
    for (int k = 0; k < n; k++) {
        char line[512];
        size_t len = lens[k] < sizeof line - 1 ? lens[k] : sizeof line - 1;
        memcpy(line, starts[k], len);
        line[len] = 0;
        int w = tm_text_width(t, font, line);
        tm_text_draw(t, font, line, box.x + (box.w - w) / 2, y + k * lh, color, px, stride, c);
    }
    return n;
}
