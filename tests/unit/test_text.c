/* test_text.c — the station's text (app/draw/text.h) with Debian's DejaVu
 * fonts: every symbol the labels and messages use has its own glyph (not
 * the '?' an unknown code point shows as), and a prompt-sized line is
 * wider than a small one. */
#include "tm_test.h"

#include <stdio.h>
#include <string.h>

#include "draw/text.h"
#include "tm_config.h"

static tm_text_t text;

static void test_symbols_have_glyphs(void **st)
{
    (void)st;
    char err[256];
    if (tm_text_init(&text, TM_FONT_PATH, TM_FONT_BOLD_PATH, 20, err, sizeof err) != 0) fail_msg("%s", err);
    static const char *const symbols[] = {
        "\xe2\x97\x80", "\xe2\x96\xb6", "\xe2\x96\xa0", "\xe2\x97\x8f",   /* ◀ ▶ ■ ● */
        "\xe2\x80\x94", "\xe2\x80\xa6", "\xc2\xb7",                       /* — … ·   */
    };
    int q = tm_text_width(&text, TM_FONT_PROMPT, "?");
    for (size_t i = 0; i < sizeof symbols / sizeof symbols[0]; i++) {
        int w = tm_text_width(&text, TM_FONT_PROMPT, symbols[i]);
        if (w == q) fail_msg("symbol %zu is drawn as '?'", i);
    }
    assert_true(tm_text_width(&text, TM_FONT_PROMPT, "Playing") > tm_text_width(&text, TM_FONT_SMALL, "Playing"));
    /* an unknown code point reads as '?' */
    assert_int_equal(tm_text_width(&text, TM_FONT_PROMPT, "\xe2\x98\x83"), q);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_symbols_have_glyphs),
    };
    return cmocka_run_group_tests_name("text", tests, NULL, NULL);
}
