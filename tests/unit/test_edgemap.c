/* test_edgemap.c — the edge map (app/shadow/edgemap.c, design §4.1) on
 * synthetic images with hand-computable answers: a straight step edge has
 * gradient magnitude only at the step and the orientation level of its
 * normal (0 for a vertical edge, 16 at 45°, 32 for a horizontal one); a
 * rectangle update equals the same pixels of a full computation. */
#include "tm_test.h"

#include <stdlib.h>
#include <string.h>

#include "draw_helpers.h"
#include "shadow/edgemap.h"

static uint8_t g_img[TM_EDGE_PIXELS];
static tm_edgemap_t g_em, g_em2;
static tm_edgemap_work_t g_ework;

static void image_fill(uint8_t v) { memset(g_img, v, sizeof g_img); }

static int setup(void **state)
{
    tm_edgemap_work_init(&g_ework);
    return 0;
}

static void test_edgemap_step(void **state)
{
    image_step(g_img, 150.0f, 0.0f, 1.0f, 0.0f);                 /* vertical edge */
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            int i = y * TM_EDGE_SIZE + x;
            if (x < 147 || x > 152) assert_int_equal(g_em.mag[i], 0);
            if (x == 149 || x == 150) {
                assert_true(g_em.mag[i] > 0);
                /* gradient along +x: normal orientation 0 (level 0) */
                assert_int_equal(g_em.ori[i], 0);
            }
        }
    /* a horizontal edge: normal at 90°, level 32 of 64 */
    image_step(g_img, 0.0f, 100.0f, 0.0f, 1.0f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(g_em.ori[99 * TM_EDGE_SIZE + 10], TM_EDGE_ORI_LEVELS / 2);
    /* a 45° edge, normal (1, 1)/√2: level 16 */
    image_step(g_img, 150.0f, 150.0f, 0.7071f, 0.7071f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    int i = 150 * TM_EDGE_SIZE + 149;
    assert_true(g_em.mag[i] > 0);
    assert_true(abs((int)g_em.ori[i] - TM_EDGE_ORI_LEVELS / 4) <= 1);
}

/* A rectangle update equals the same pixels of a full computation. */
static void test_edgemap_rect_matches_full(void **state)
{
    image_fill(255);
    image_line(g_img, 20, 30, 280, 250, 3);
    image_line(g_img, 40, 260, 200, 10, 2);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    memset(&g_em2, 0xAA, sizeof g_em2);
    tm_box_t r = { 0, 0, 137, 300 }, r2 = { 137, 0, 300, 151 },
                      r3 = { 137, 151, 300, 300 };
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r);
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r2);
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r3);
    assert_memory_equal(g_em.mag, g_em2.mag, sizeof g_em.mag);
    assert_memory_equal(g_em.ori, g_em2.ori, sizeof g_em.ori);
    tm_box_t all = { -5, -5, 400, 400 };
    assert_true(tm_edgemap_count_rect(&g_em, all) > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edgemap_step),
        cmocka_unit_test(test_edgemap_rect_matches_full),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
