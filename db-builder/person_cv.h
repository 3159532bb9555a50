/* person_cv.h — the person's edges alone, out of a sequence of edge images
 * of one person (design §6: "the shadow never shows background"), for the
 * offline db-builder's image folders (tracemove-db build --person-only).
 *
 * Input: the frames of one sequence in order, 300×300 grey, dark edges on
 * white, each cropped around the walking person (the authors' edge images:
 * the crop follows the person, so the person stays in the middle and the
 * room slides past).  Method (OpenCV, person_cv.cpp):
 *   1. the background's shift between consecutive frames: phase
 *      correlation of the edges with the middle band (the person) blanked;
 *   2. an edge pixel is the person's when the frames 2–4 before and after,
 *      each moved by its background shift, do not have it (second-best of
 *      up to six neighbours, ±1 px): the room's lines recur in them, the
 *      person, who moves with the crop, does not;
 *   3. the remaining pixels are closed into blobs and the largest blob
 *      near the middle, with the blobs inside its box, widened by a few
 *      pixels, is the person's region; every edge inside it is kept
 *      (inner lines of the clothes too), everything else becomes paper.
 * Sequences shorter than 5 frames cannot be told apart from their room and
 * are kept whole (the return value says how many frames were masked).
 *
 * Limits: a room that moves with the person (a fixed crop of a fixed
 * camera with the person walking through) is treated as background only
 * where the person is not; people walking together are one region.
 * Builder-only; allocates; C interface over C++17 and OpenCV 4 (only when
 * TM_HAVE_OPENCV). */
#ifndef TM_PERSON_CV_H
#define TM_PERSON_CV_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TM_PERSON_SIZE 300

/* frames[i] (n of them, TM_PERSON_SIZE² grey each) to out[i] (may be the
 * same buffers): the person's edges on white.  Returns the number of
 * frames masked (0 when the sequence is too short and out is a copy), or
 * -1 with a sentence in err. */
int tm_cv_person_edges(const uint8_t *const *frames, uint8_t *const *out, int n,
                       char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
