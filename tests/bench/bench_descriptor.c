/* bench_descriptor.c — cost of the static-hint descriptor path (design §8):
 * edge map of the 300×300 query image, BICE of one 60×60 patch, the 20
 * min-hash sketches of one descriptor, and a full query grid (17 × 17
 * patches described and sketched).
 *
 *   bench_descriptor                 wall-clock medians over repetitions
 *   bench_descriptor OP N            run OP (edgemap | bice | minhash |
 *                                    grid | none) N times, for
 *                                    ../shared/tools/arm-insns: the cost of
 *                                    one OP is (count(N) − count(0)) / N
 *
 * The input is a deterministic synthetic drawing (40 strokes of 1–3 px over
 * the figure area), so the program needs no data and cross-builds with
 * nothing but app/{edgemap,bice,minhash}.c and libm. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "draw_helpers.h"
#include "shadow/bice.h"
#include "shadow/edgemap.h"
#include "shadow/minhash.h"

static uint8_t g_img[TM_EDGE_PIXELS];
static tm_edgemap_t g_em;
static tm_edgemap_work_t g_ework;
static tm_bice_work_t g_bwork;
static tm_minhash_t g_mh;
static volatile uint32_t g_sink;

static void drawing_make(void)
{
    memset(g_img, 255, sizeof g_img);
    uint32_t s = 12345;
    for (int i = 0; i < 40; i++) {
        float v[5];
        for (int k = 0; k < 5; k++) { s = s * 1664525u + 1013904223u; v[k] = (float)(s >> 8) / (float)(1u << 24); }
        image_line(g_img, 60 + 180 * v[0], 20 + 260 * v[1], 60 + 180 * v[2], 20 + 260 * v[3], 1 + 2 * v[4]);
    }
}

static tm_bice_t g_desc;

static void op_run(const char *op)
{
    if (!strcmp(op, "edgemap")) {
        tm_edgemap_compute(&g_em, g_img, &g_ework);
    } else if (!strcmp(op, "bice")) {
        g_sink += (uint32_t)tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_QUERY_PERMILLE,
                                                   &g_desc, &g_bwork);
    } else if (!strcmp(op, "minhash")) {
        uint32_t sk[TM_MINHASH_N];
        tm_minhash_sketch(&g_mh, &g_desc, sk);
        g_sink += sk[0];
    } else if (!strcmp(op, "grid")) {
        for (int qy = 0; qy < TM_BICE_QUERY_GRID; qy++)
            for (int qx = 0; qx < TM_BICE_QUERY_GRID; qx++) {
                tm_bice_t d;
                if (!tm_bice_describe_patch(&g_em, qx * TM_BICE_QUERY_STRIDE, qy * TM_BICE_QUERY_STRIDE,
                                            TM_BICE_BLANK_QUERY_PERMILLE, &d, &g_bwork))
                    continue;
                uint32_t sk[TM_MINHASH_N];
                tm_minhash_sketch(&g_mh, &d, sk);
                g_sink += sk[0];
            }
    }
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* median over 31 samples of `inner` runs each, in ns per run */
static double median_ns(const char *op, int inner)
{
    double t[31];
    for (int s = 0; s < 31; s++) {
        double t0 = now_ns();
        for (int i = 0; i < inner; i++) op_run(op);
        t[s] = (now_ns() - t0) / inner;
    }
    qsort(t, 31, sizeof t[0], cmp_d);
    return t[15];
}

int main(int argc, char **argv)
{
    tm_edgemap_work_init(&g_ework);
    tm_bice_work_init(&g_bwork);
    tm_minhash_init(&g_mh, TM_MINHASH_SEED);
    drawing_make();
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_QUERY_PERMILLE, &g_desc, &g_bwork);
    if (argc == 3) {
        int n = atoi(argv[2]);
        for (int i = 0; i < n; i++) op_run(argv[1]);
        return 0;
    }
    int described = 0;
    for (int qy = 0; qy < TM_BICE_QUERY_GRID; qy++)
        for (int qx = 0; qx < TM_BICE_QUERY_GRID; qx++) {
            tm_bice_t d;
            described += tm_bice_describe_patch(&g_em, qx * TM_BICE_QUERY_STRIDE, qy * TM_BICE_QUERY_STRIDE,
                                                TM_BICE_BLANK_QUERY_PERMILLE, &d, &g_bwork);
        }
    tm_box_t r = { 120, 120, 180, 180 };
    printf("synthetic drawing: %d of %d query patches non-blank; centre patch %d edge px, %d bits set\n",
           described, TM_BICE_QUERY_GRID * TM_BICE_QUERY_GRID, tm_edgemap_count_rect(&g_em, r),
           tm_bice_count_bits(&g_desc));
    printf("edge map 300x300        median %8.1f us\n", median_ns("edgemap", 3) / 1e3);
    printf("BICE, one patch         median %8.2f us\n", median_ns("bice", 50) / 1e3);
    printf("min-hash, 20 sketches   median %8.3f us\n", median_ns("minhash", 2000) / 1e3);
    printf("query grid (%d patches) median %8.1f us\n", described, median_ns("grid", 2) / 1e3);
    return 0;
}
