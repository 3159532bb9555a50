/* bench_guess.c — the cost of the skeleton guess (motion/guess.h) on the
 * visitor figures of the evaluation (tests/eval/visitor_figures.h), figures
 * not assertions.
 *
 *   bench_guess                 x86: median and worst time of one guess
 *                               over the 240 figures, the largest slice and
 *                               the most slices (work units)
 *   bench_guess --fig K --reps N [--upto S] [--budget U]
 *                               N guesses of figure K (only the first S
 *                               slices of each with --upto), for
 *                               ../shared/tools/arm-insns: the cost of a
 *                               guess is (count(N) − count(M)) / (N − M),
 *                               of slice S the difference of --upto S and
 *                               --upto S−1 over N.
 * The figure is drawn once, outside the repetitions. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../eval/visitor_figures.h"
#include "motion/guess.h"

static tm_doc_t doc;
static tm_guess_t guess;

static void draw(int k)
{
    int st = k / 120, v = (k / 24) % 5, a = (k / 6) % 4, l = (k / 2) % 3, p = k % 2;
    vf_spec_t sp = { (vf_view_t)v, (vf_arms_t)a, (vf_legs_t)l, (vf_props_t)p, (vf_style_t)st };
    vf_figure_t fig;
    vf_make(&sp, 320, 300, 310, &fig);
    vf_hand = (vf_hand_t){ 0.006f, 0.012f, fig.height, 12345u + (unsigned)k * 7919u, 0 };
    tm_doc_init(&doc);
    vf_draw(&doc, &sp, &fig);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int fig = -1, reps = 1, upto = 1000;
    uint32_t budget = TM_GUESS_SLICE_UNITS;
    for (int i = 1; i + 1 < argc; i++) {
        if (!strcmp(argv[i], "--fig")) fig = atoi(argv[i + 1]);
        if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
        if (!strcmp(argv[i], "--upto")) upto = atoi(argv[i + 1]);
        if (!strcmp(argv[i], "--budget")) budget = (uint32_t)atoi(argv[i + 1]);
    }
    if (fig >= 0) {
        draw(fig);
        for (int r = 0; r < reps; r++) {
            tm_guess_begin(&guess, &doc, doc.cur, NULL);
            for (int s = 0; s < upto && !tm_guess_step(&guess, budget); s++) {}
        }
        printf("figure %d: %u slices, largest %u units, stage %d, grid %dx%d, axis %u cells, %d stroke ends\n", fig,
               guess.slices, guess.max_slice_units, guess.stage, guess.gw, guess.gh, guess.n_list, guess.n_stroke_ends);
        return 0;
    }
    static double ms[240];
    uint32_t max_units = 0, max_slices = 0;
    int worst = 0;
    for (int k = 0; k < 240; k++) {
        draw(k);
        double t0 = now_ms();
        tm_guess_begin(&guess, &doc, doc.cur, NULL);
        while (!tm_guess_step(&guess, TM_GUESS_SLICE_UNITS)) {}
        ms[k] = now_ms() - t0;
        if (ms[k] > ms[worst]) worst = k;
        if (guess.max_slice_units > max_units) max_units = guess.max_slice_units;
        if (guess.slices > max_slices) max_slices = guess.slices;
    }
    double worst_ms = ms[worst];
    qsort(ms, 240, sizeof ms[0], cmp);
    printf("skeleton guess, 240 visitor figures: median %.2f ms, worst %.2f ms (figure %d); "
           "largest slice %u units (budget %u), at most %u slices\n",
           ms[120], worst_ms, worst, max_units, (unsigned)TM_GUESS_SLICE_UNITS, max_slices);
    return 0;
}
