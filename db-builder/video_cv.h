/* video_cv.h — photos and video frames turned into 300×300 figure edge images
 * (design §4.1, §6), for the offline db-builder only.
 *
 * A plain C interface over OpenCV 4 (video_cv.cpp is C++17; nothing of
 * OpenCV leaks through this header).  The video path: background
 * subtraction (MOG2, warmed up, shadows removed), morphology, connected
 * components filtered to standing-person blobs, loose tracking so one person
 * gives a sequence, then edges (Canny or EdgeDrawing on the grey crop plus
 * the silhouette of the foreground mask, short fragments dropped) normalised
 * to the database frame: figure ~80 % of 300 px tall, centred, dark edges on
 * white, 8-bit grey — the convention of the authors' edge images.
 *
 * Limits: a fixed camera (background subtraction); people who touch the
 * frame border, or walk merged with someone else, are skipped rather than
 * guessed at.  Every function returns an error as one sentence naming the
 * file, never crashes on bad input, and allocates (builder-only code).
 * Built only when pkg-config finds opencv4 (db-builder/video.mk defines
 * TM_HAVE_OPENCV=1 then). */
#ifndef TM_VIDEO_CV_H
#define TM_VIDEO_CV_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TM_CV_FIGURE_SIZE 300   /* output side, as every database figure */

typedef enum {
    TM_CV_EDGE_CANNY = 0,       /* cv::Canny, thresholds from the crop */
    TM_CV_EDGE_DRAWING = 1      /* cv::ximgproc::EdgeDrawing (long chains) */
} tm_cv_edge_method_t;

typedef struct {
    int frame_step;        /* look for figures every Nth frame (≥ 1) */
    int max_figures;       /* stop after this many figures; 0 = no limit */
    int min_blob_height;   /* a person blob is at least this tall, frame px */
    int warmup_frames;     /* frames the background model learns first */
    int min_track_frames;  /* a track must be seen this often before it
                              yields figures (drops flicker blobs) */
    int min_edge_length;   /* edge fragments with fewer pixels, at 300 px
                              scale, are dropped (people draw long edges) */
    tm_cv_edge_method_t edge_method;
} tm_cv_video_opts_t;

/* One figure's origin: where in the video it came from. */
typedef struct {
    int frame;             /* 0-based frame index */
    int x, y, w, h;        /* the blob's box in that frame, frame pixels */
    int blob_id;           /* track id: equal for one person's sequence */
} tm_cv_figure_info_t;

/* A rectangle in image pixels (for a photo crop). */
typedef struct {
    int x, y, w, h;
} tm_cv_rect_t;

typedef struct tm_cv_video tm_cv_video_t;

/* The defaults: step 2, no limit, 40 px, 30 warm-up frames, 3 track frames,
 * 24 px fragments, Canny. */
void tm_cv_video_opts_default(tm_cv_video_opts_t *o);

/* 1 when this OpenCV build has ximgproc's EdgeDrawing. */
int tm_cv_have_edge_drawing(void);

/* Opens a video and warms the background model up.  o may be NULL (the
 * defaults).  0 ok; -1 with a sentence in err (missing file, no decoder,
 * no frames, absurd frame size, bad options). */
int tm_cv_video_open(tm_cv_video_t **out, const char *path,
                     const tm_cv_video_opts_t *o, char *err, size_t errlen);

/* The next figure: a 300×300 grey edge image of one person cropped from a
 * frame, and where it came from (info may be NULL).  1 with an image, 0 at
 * the end of the video (or max_figures), -1 on error. */
int tm_cv_video_next(tm_cv_video_t *v, uint8_t out[TM_CV_FIGURE_SIZE * TM_CV_FIGURE_SIZE],
                     tm_cv_figure_info_t *info, char *err, size_t errlen);

/* Frames decoded so far (for reports). */
int tm_cv_video_frames_read(const tm_cv_video_t *v);

void tm_cv_video_close(tm_cv_video_t *v);

/* A photo of a person (any format OpenCV reads) to an edge image.  crop,
 * if not NULL, is the person's box: it is scaled to ~80 % of the height and
 * centred, as a video figure; without it the whole photo is fitted into the
 * frame.  o may be NULL.  0 ok; -1 with a sentence in err. */
int tm_cv_photo_edges(const char *path, const tm_cv_rect_t *crop,
                      const tm_cv_video_opts_t *o,
                      uint8_t out[TM_CV_FIGURE_SIZE * TM_CV_FIGURE_SIZE],
                      char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
