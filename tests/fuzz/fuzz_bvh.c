/* fuzz_bvh.c — libFuzzer target for the motion-capture parsers (bvh.h):
 * the bytes are parsed as BVH (and, when that succeeds, mapped and turned
 * into canonical motion and one prepared clip) and as the authors' planar
 * ".3d" format.  Every result must be either success or an error message on
 * one line; crashes, leaks and out-of-bounds reads are what the sanitizers
 * catch.  Built as a replay program with tests/fuzz/replay_main.c by
 * `make BUILD=... BUILD/fuzz/fuzz_bvh`, or with
 *   clang -std=c11 -D_GNU_SOURCE -fsanitize=fuzzer,address -Iapp
 *         tests/fuzz/fuzz_bvh.c app/io/bvh_*.c app/io/joint_names.c
 *         app/io/tm3d.c app/io/motion_prep.c app/motion/skeleton.c -lm
 * Seeds: tests/fuzz/corpus/bvh/. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/bvh.h"
#include "io/motion_prep.h"

static void check_one_line(const char *err)
{
    /* The API promises one line; a newline in a message is a bug. */
    if (strchr(err, '\n')) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[TM_BVH_ERR_MAX];
    const char *text = (const char *)data;
    tm_bvh_t bvh;
    err[0] = '\0';
    tm_bvh_status_t st = tm_bvh_parse(&bvh, text, size, "fuzz.bvh", err,
                                      sizeof err);
    if (st) {
        if (!err[0]) abort(); /* every failure says why */
        check_one_line(err);
    } else {
        if (bvh.n_frames > 0) {
            /* Exercise FK on the first and last frame. */
            float *pos = malloc((size_t)bvh.n_joints * 6 * sizeof *pos);
            if (pos) {
                tm_bvh_pose(&bvh, 0, pos, pos + bvh.n_joints * 3);
                tm_bvh_pose(&bvh, bvh.n_frames - 1, pos, NULL);
                free(pos);
            }
        }
        tm_motion3d_t m;
        if (tm_bvh_to_motion(&bvh, NULL, "fuzz.bvh", &m, err, sizeof err) ==
            TM_BVH_OK) {
            tm_motion_params_t p;
            tm_motion_params_default(&p);
            p.n_views = 2;
            tm_clip2d_t clip, mirror;
            if (tm_motion_prepare(&m, NULL, &p, &clip, err, sizeof err) ==
                TM_MOTION_OK) {
                if (tm_clip2d_mirror(&clip, &mirror) == TM_MOTION_OK)
                    tm_clip2d_free(&mirror);
                tm_clip2d_free(&clip);
            }
            tm_motion3d_free(&m);
        } else {
            check_one_line(err);
        }
        tm_bvh_free(&bvh);
    }

    tm_motion3d_t m3;
    if (tm_tm3d_parse(text, size, "fuzz.3d", 30.0f, &m3, err, sizeof err) ==
        TM_BVH_OK)
        tm_motion3d_free(&m3);
    else
        check_one_line(err);
    return 0;
}
