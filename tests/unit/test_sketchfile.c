/* test_sketchfile.c — drawings from outside as document strokes
 * (app/io/sketchfile.c), on small hand-written inputs whose samples can be
 * worked out by hand.
 *
 * The fit: a drawing whose points span 100 × 50 units is scaled by
 * 0.8 · 600 / 100 = 4.8 and centred on the 600-unit canvas, so x 0 → 60,
 * x 100 → 540, y 0 → 180, y 50 → 420.  Every case below draws in that box
 * (or says otherwise).  SVG: lines, H and V, relative commands, implicit
 * lines after M, Z, curves (flattened, ending exactly on their end point),
 * several paths and subpaths; Quick, Draw! ndjson: strokes, the line
 * chosen, the raw format's time arrays.  Bad input: one sentence naming
 * the file (and the line for ndjson), nothing added. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "doc/doc.h"
#include "io/sketchfile.h"

static tm_doc_t doc;   /* large: static */
static char err[400];

static int svg(const char *text)
{
    tm_doc_init(&doc);
    err[0] = 0;
    return tm_sketch_parse_svg(&doc, text, strlen(text), "d.svg", err, sizeof err);
}

static int ndjson(const char *text, int line)
{
    tm_doc_init(&doc);
    err[0] = 0;
    return tm_sketch_parse_ndjson(&doc, text, strlen(text), line, "q.ndjson", err, sizeof err);
}

static const tm_stroke_t *stroke(uint32_t k)
{
    const tm_frame_t *f = tm_doc_frame_at_c(&doc, doc.cur);
    assert_true(k < f->n);
    const tm_stroke_t *s = tm_doc_stroke_c(&doc, f->strokes[k]);
    assert_non_null(s);
    return s;
}

/* Stroke k has exactly the n samples xy (canvas units, within 1e-3). */
static void expect_samples(uint32_t k, const float (*xy)[2], uint32_t n)
{
    const tm_stroke_t *s = stroke(k);
    const tm_sample_t *p = tm_doc_stroke_samples(&doc, s);
    if (s->n_samples != n) fail_msg("stroke %u: %u samples, want %u", k, s->n_samples, n);
    for (uint32_t i = 0; i < n; i++)
        if (fabsf(p[i].x - xy[i][0]) > 1e-3f || fabsf(p[i].y - xy[i][1]) > 1e-3f)
            fail_msg("stroke %u sample %u: (%.4f, %.4f), want (%.4f, %.4f)", k, i, p[i].x, p[i].y,
                     xy[i][0], xy[i][1]);
}

static void expect_consistent(void)
{
    char why[200];
    if (tm_doc_check(&doc, why, sizeof why) != 0) fail_msg("%s", why);
}

static void test_svg_lines(void **state)
{
    (void)state;
    static const float box[3][2] = { { 60, 180 }, { 540, 180 }, { 540, 420 } };
    assert_int_equal(svg("<svg><path d=\"M 0 0 L 100 0 L 100 50\"/></svg>"), 1);
    assert_string_equal(err, "");
    expect_samples(0, box, 3);
    /* pressure and time of the samples, and the stroke's ink */
    const tm_stroke_t *s = stroke(0);
    const tm_sample_t *p = tm_doc_stroke_samples(&doc, s);
    assert_true(p[0].p == 0.6f && p[2].p == 0.6f);
    assert_int_equal(p[0].t, 0);
    assert_int_equal(p[2].t, 16);
    assert_true(s->width == TM_INK_WIDTH);
    /* the same with H and V, commas, exponents, single quotes */
    assert_int_equal(svg("<path fill='none' d='M0,0H1e2V5E1'>"), 1);
    expect_samples(0, box, 3);
    /* relative commands */
    assert_int_equal(svg("<path d=\"m 0 0 l 100 0 l 0 50\"/>"), 1);
    expect_samples(0, box, 3);
    assert_int_equal(svg("<path d=\"m 0 0 h 100 v 50\"/>"), 1);
    expect_samples(0, box, 3);
    /* pairs after M are lines (after m, relative lines) */
    assert_int_equal(svg("<path d=\"M 0 0 100 0 100 50\"/>"), 1);
    expect_samples(0, box, 3);
    assert_int_equal(svg("<path d=\"m 0 0 100 0 0 50\"/>"), 1);
    expect_samples(0, box, 3);
    expect_consistent();
}

static void test_svg_close_and_subpaths(void **state)
{
    (void)state;
    /* Z goes back to the subpath's start: a closed triangle, 4 samples */
    static const float tri[4][2] = { { 60, 180 }, { 540, 180 }, { 540, 420 }, { 60, 180 } };
    assert_int_equal(svg("<path d=\"M0 0 L100 0 L100 50 Z\"/>"), 1);
    expect_samples(0, tri, 4);
    /* a second M starts a second stroke; two paths, three strokes */
    static const float a[2][2] = { { 60, 180 }, { 540, 180 } }, b[2][2] = { { 60, 420 }, { 540, 420 } },
                       c[2][2] = { { 300, 180 }, { 300, 420 } };
    assert_int_equal(svg("<svg>\n<path d=\"M0 0 L100 0 M0 50 L100 50\"/>\n"
                         "<path\td=\"M50 0 V50\"/></svg>"), 3);
    expect_samples(0, a, 2);
    expect_samples(1, b, 2);
    expect_samples(2, c, 2);
    /* a <path> without d adds nothing; other elements are not read */
    assert_int_equal(svg("<path id=\"x\"/><rect width=\"9\"/><path d=\"M0 0 L100 50\"/>"), 1);
    assert_int_equal(stroke(0)->n_samples, 2);
    expect_consistent();
}

static void test_svg_curves(void **state)
{
    (void)state;
    /* a cubic is flattened into 4..64 pieces, about 2 units each; its
     * control polygon here is 100 + 50 + 100 = 250 units: 64 pieces */
    assert_int_equal(svg("<path d=\"M0 0 C 0 50 100 50 100 0\"/>"), 1);
    const tm_stroke_t *s = stroke(0);
    const tm_sample_t *p = tm_doc_stroke_samples(&doc, s);
    assert_int_equal(s->n_samples, 65);
    /* the curve's own extent is 100 × 37.5 (its peak: ¾ of the control
     * height): scale 4.8, y centred, so the ends are at y = 300 − 18.75·4.8 */
    assert_true(fabsf(p[0].x - 60) < 1e-3f && fabsf(p[0].y - 210) < 1e-3f);
    assert_true(fabsf(p[64].x - 540) < 1e-3f && fabsf(p[64].y - 210) < 1e-3f);
    assert_true(fabsf(p[32].x - 300) < 1e-3f && fabsf(p[32].y - 390) < 1e-3f);
    /* a short cubic gets the minimum of 4 pieces */
    assert_int_equal(svg("<path d=\"M0 0 C 1 0 2 0 3 0 L 3 1\"/>"), 1);
    assert_int_equal(stroke(0)->n_samples, 1 + 4 + 1);
    /* S reflects the last control point: the same curve as C written in full */
    assert_int_equal(svg("<path d=\"M0 0 C 0 50 50 50 50 25 S 100 0 100 50\"/>"), 1);
    uint32_t n_s = stroke(0)->n_samples;
    static tm_sample_t with_s[200];
    memcpy(with_s, tm_doc_stroke_samples(&doc, stroke(0)), n_s * sizeof with_s[0]);
    assert_int_equal(svg("<path d=\"M0 0 C 0 50 50 50 50 25 C 50 0 100 0 100 50\"/>"), 1);
    assert_int_equal(stroke(0)->n_samples, n_s);
    assert_memory_equal(tm_doc_stroke_samples(&doc, stroke(0)), with_s, n_s * sizeof with_s[0]);
    /* Q is its cubic with controls at ⅔; T reflects Q's control */
    assert_int_equal(svg("<path d=\"M0 0 Q 50 75 100 0\"/>"), 1);
    n_s = stroke(0)->n_samples;
    memcpy(with_s, tm_doc_stroke_samples(&doc, stroke(0)), n_s * sizeof with_s[0]);
    assert_int_equal(svg("<path d=\"M0 0 C 33.333333 50 66.666667 50 100 0\"/>"), 1);
    assert_int_equal(stroke(0)->n_samples, n_s);
    const tm_sample_t *q = tm_doc_stroke_samples(&doc, stroke(0));
    for (uint32_t i = 0; i < n_s; i++)
        assert_true(fabsf(q[i].x - with_s[i].x) < 1e-2f && fabsf(q[i].y - with_s[i].y) < 1e-2f);
    assert_int_equal(svg("<path d=\"M0 0 Q 25 50 50 0 T 100 0\"/>"), 1);
    p = tm_doc_stroke_samples(&doc, stroke(0));
    s = stroke(0);
    /* the T half mirrors the Q half: it dips where the Q half rose */
    assert_true(p[s->n_samples / 4].y > 300 && p[3 * s->n_samples / 4].y < 300);
    expect_consistent();
}

static void test_svg_bad_input(void **state)
{
    (void)state;
    static const struct { const char *text, *message; } cases[] = {
        { "<svg></svg>", "The drawing d.svg has no <path d=\"...\"> element." },
        { "<svg><path d=\"M0 0 L1 1\"", "The drawing d.svg has a <path> element that never closes." },
        { "<path d=\"M0 0 A 5 5 0 0 1 10 10\"/>",
          "The drawing d.svg uses the path command 'A', which is not read (M L H V C S Q T Z are)." },
        { "<path d=\"10 10 L 0 0\"/>", "The drawing d.svg has a path that does not start with a command." },
        { "<path d=\"M0 0 L 5 x\"/>", "The drawing d.svg has a path command 'L' with a missing or bad number." },
        { "<path d=\"M0 0 C 1 2 3\"/>", "The drawing d.svg has a path command 'C' with a missing or bad number." },
        { "<path d=\"M1e9 0 L 1 1\"/>", "The drawing d.svg has a path command 'M' with a missing or bad number." },
        { "<path d=\"M0 0 L1 1 Z 5 5\"/>",
          "The drawing d.svg has a path with something other than a command after Z." },
        { "<path d=\"M5 5 L 5 5\"/>", "The drawing d.svg has no extent (all its points are the same)." },
        { "<path d=\"\"/>", "The drawing d.svg has no strokes." },
    };
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int n = svg(cases[i].text);
        if (n != -1 || strcmp(err, cases[i].message))
            fail_msg("%s: returned %d, \"%s\"; want -1, \"%s\"", cases[i].text, n, err, cases[i].message);
        assert_int_equal(tm_doc_frame_at_c(&doc, 0)->n, 0);
        expect_consistent();
    }
}

static void test_ndjson_strokes(void **state)
{
    (void)state;
    static const float a[3][2] = { { 60, 180 }, { 540, 180 }, { 540, 420 } }, b[2][2] = { { 60, 420 }, { 300, 420 } };
    const char *one = "{\"word\":\"cat\",\"countrycode\":\"FR\",\"drawing\":"
                      "[[[0,100,100],[0,0,50]],[[0,50],[50,50]]]}\n";
    assert_int_equal(ndjson(one, 0), 2);
    assert_string_equal(err, "");
    expect_samples(0, a, 3);
    expect_samples(1, b, 2);
    /* spaces, and the raw format's third (time) array, are fine */
    assert_int_equal(ndjson("{\"drawing\" : [ [ [0, 100, 100], [0, 0, 50], [0, 10, 20] ] ] }", 0), 1);
    expect_samples(0, a, 3);
    /* the line is the n-th drawing, blank lines not counted */
    const char *three = "{\"drawing\":[[[0,1],[0,0]]]}\n\n  \n"
                        "{\"drawing\":[[[0,100,100],[0,0,50]]]}\n"
                        "{\"drawing\":[[[0,50],[50,50]]]}";
    assert_int_equal(ndjson(three, 1), 1);
    expect_samples(0, a, 3);
    assert_int_equal(ndjson(three, 2), 1);
    assert_int_equal(stroke(0)->n_samples, 2);
    expect_consistent();
}

static void test_ndjson_bad_input(void **state)
{
    (void)state;
    static const struct { const char *text; int line; const char *message; } cases[] = {
        { "{\"drawing\":[[[0,1],[0,0]]]}\n", 1, "The drawing q.ndjson has no drawing number 1 (it has 1)." },
        { "", 0, "The drawing q.ndjson has no drawing number 0 (it has 0)." },
        { "\n\n{\"word\":\"cat\"}\n", 0,
          "q.ndjson:3: no \"drawing\" in this line (is it Quick, Draw! simplified ndjson?)." },
        { "{\"drawing\":[[[1,2,3],[4,5]]]}", 0,
          "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes." },
        { "{\"drawing\":[[[],[]]]}", 0, "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes." },
        { "{\"drawing\":[[[1,x],[4,5]]]}", 0,
          "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes." },
        { "{\"drawing\": 5}", 0, "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes." },
        { "{\"drawing\":[[[0,1],[0,1]]", 0,
          "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes." },
        { "{\"word\":\"x\",\"drawing\":[]}", 0, "The drawing q.ndjson has no strokes." },
        { "{\"drawing\":[[[7,7],[3,3]]]}", 0, "The drawing q.ndjson has no extent (all its points are the same)." },
    };
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int n = ndjson(cases[i].text, cases[i].line);
        if (n != -1 || strcmp(err, cases[i].message))
            fail_msg("%s: returned %d, \"%s\"; want -1, \"%s\"", cases[i].text, n, err, cases[i].message);
        assert_int_equal(tm_doc_frame_at_c(&doc, 0)->n, 0);
        expect_consistent();
    }
}

/* Numbers of any length are read from the input itself: a 56-digit number
 * with a 7-character exponent (which once overran a 64-byte buffer) is
 * refused as a bad number, and long but reasonable ones read exactly. */
static void test_long_numbers(void **state)
{
    (void)state;
    char big[200], svgtext[600], nd[600];
    memset(big, '7', 56);
    snprintf(big + 56, sizeof big - 56, "e+99999");
    snprintf(svgtext, sizeof svgtext, "<path d=\"M0 0 L %s 5\"/>", big);
    assert_int_equal(svg(svgtext), -1);
    assert_string_equal(err, "The drawing d.svg has a path command 'L' with a missing or bad number.");
    snprintf(nd, sizeof nd, "{\"drawing\":[[[0,%s],[0,5]]]}", big);
    assert_int_equal(ndjson(nd, 0), -1);
    assert_string_equal(err, "q.ndjson:1: the \"drawing\" is not a list of [[x...], [y...]] strokes.");
    /* 80 characters that mean 100 and 50: 0.000…0001e+… and 50.000…000 */
    char hundred[120], fifty[120];
    snprintf(hundred, sizeof hundred, "0.%0*d1e%d", 70, 0, 73);     /* 1e-71 × 1e73 */
    snprintf(fifty, sizeof fifty, "50.%0*d", 77, 0);
    snprintf(svgtext, sizeof svgtext, "<path d=\"M0 0 L %s %s L 0 50\"/>", hundred, fifty);
    assert_true(strlen(hundred) > 64 && strlen(fifty) > 64);
    assert_int_equal(svg(svgtext), 1);
    snprintf(nd, sizeof nd, "{\"drawing\":[[[0,%s,0],[0,%s,50]]]}", hundred, fifty);
    assert_int_equal(ndjson(nd, 0), 1);
    const tm_stroke_t *k = stroke(0);
    assert_int_equal(k->n_samples, 3);
    tm_sample_t got[3];
    memcpy(got, tm_doc_stroke_samples(&doc, k), sizeof got);
    assert_int_equal(ndjson("{\"drawing\":[[[0,100,0],[0,50,50]]]}", 0), 1);
    assert_memory_equal(got, tm_doc_stroke_samples(&doc, stroke(0)), sizeof got);
    expect_consistent();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_svg_lines),
        cmocka_unit_test(test_svg_close_and_subpaths),
        cmocka_unit_test(test_svg_curves),
        cmocka_unit_test(test_svg_bad_input),
        cmocka_unit_test(test_ndjson_strokes),
        cmocka_unit_test(test_ndjson_bad_input),
        cmocka_unit_test(test_long_numbers),
    };
    return cmocka_run_group_tests_name("sketchfile", tests, NULL, NULL);
}
