/* moving_clips.h — the clip measurements the moving hint's default next
 * pose needs (moving_clips.c), private to app/motion/: clip height and
 * pace, the live part of a cyclic clip, a clip's cached or measured loop
 * and live end, where a clip goes on when it ends and where a one-shot
 * clip matched near its end plays from.  No allocation, no state. */
#ifndef TM_MOTION_MOVING_CLIPS_H
#define TM_MOTION_MOVING_CLIPS_H

#include "moving_hint.h"

/* The clip's height (its own, or its last frame's in 2D). */
float tm_moving_clip_height(const tm_motion_ref_t *c);
/* The clip's pace (cached by tm_moving_hint_measure_clips or measured). */
float tm_moving_clip_pace(const tm_motion_ref_t *c);
/* 1 when the steps from frame f on (TM_MOVING_HINT_LOOP_REST_FRAMES of
 * them) keep up at least TM_MOVING_HINT_LIVE_SPEED of the clip's pace. */
int tm_moving_frame_live(const tm_motion_ref_t *c, int f, float pace);
/* The last frame of the live part that frame t is in. */
int tm_moving_live_part_end(const tm_motion_ref_t *c, int t);
/* Clip ci's loop frame (−1: none), live end and whether a clip of its
 * label loops: from the cache, or measured on the fly. */
void tm_moving_clip_measure(const tm_motion_set_t *set, int ci, int *loop, int *live_end, int *label_loops);
/* Where clip ci goes on from frame last in another clip of its label:
 * the frame, with *clip_out, or −1. */
int tm_moving_continue_elsewhere(const tm_motion_set_t *set, int ci, int last, int view, int at_rest_too,
                                 int *clip_out);
/* The frame a clip that does not loop plays from when matched at t0. */
int tm_moving_play_from(const tm_motion_ref_t *c, int loop, int t0, int view);

#endif
