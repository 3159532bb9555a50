/* hintdb_writer.h — the hint database writer (design §5, the format in
 * shadow/hintdb.h and db-builder/FORMAT.md); used by db-builder and tests.
 *
 * Images, clips, views and skeleton are added in any number, streamed to
 * temporary files, and laid out at tm_db_writer_finish.  Output is
 * deterministic: the same calls in the same order give a byte-identical
 * file.  Memory stays bounded: postings are sorted externally (sorted runs
 * of TM_DB_WRITER_RUN pairs per table, k-way merged at finish), so only the
 * string table and the clip records grow with the input; it allocates, so
 * the app never calls it.  tm_db_writer_append_db adds a whole database (a
 * shard) so that `tracemove-db merge` can combine shards.
 *
 * Depends on shadow/hintdb.h, zlib (crc32), stdio. */
#ifndef TM_HINTDB_WRITER_H
#define TM_HINTDB_WRITER_H

#include "shadow/hintdb.h"

/* Writer memory (external sort of the postings): pairs buffered per sketch
 * table before a sorted run is spilled, and pairs read per run while
 * merging.  20 × 64 Ki × 8 B = 10 MiB of buffers, whatever the size. */
#ifndef TM_DB_WRITER_RUN
#define TM_DB_WRITER_RUN     (1u << 16)
#endif
#define TM_DB_WRITER_READ    4096u

typedef struct tm_db_writer tm_db_writer_t;

/* One image to add.  pose is read only when pose_known. */
typedef struct {
    const char *source;           /* e.g. "tracemove-edges/ml-00_2-001.png" */
    uint32_t clip;                /* TM_DB_NO_CLIP when not from a clip     */
    uint32_t frame;
    unsigned view, mirrored, pose_known;
    float pose[TM_DB_POSE_JOINTS][2];
} tm_db_image_in_t;

/* Input of tm_db_writer_add_clip (motion.h's tm_clip2d_t maps onto it):
 * tm_db_clip_t's fields without the flags (tm_db_writer_add_clip_flags). */
typedef struct {
    const char *name, *label;
    float fps;
    uint32_t frame_count, view_count, joint_count, root_dim;
    const float *joints, *bones, *root, *view_yaw;
} tm_db_clip_in_t;

typedef struct {
    uint32_t fps;                 /* project frame rate (TM_DEFAULT_FPS)    */
} tm_db_writer_params_t;

tm_db_status_t tm_db_writer_open(tm_db_writer_t **out, const char *path,
                              const tm_db_writer_params_t *params);
const char *tm_db_writer_message(const tm_db_writer_t *w);

/* Pairs buffered per sketch table before a sorted run is spilled (16 ..
 * TM_DB_WRITER_RUN, the default): smaller bounds memory tighter and lets
 * tests exercise the external merge on small inputs.  Output is the same. */
void tm_db_writer_set_run_size(tm_db_writer_t *w, uint32_t pairs);

/* The projection views (yaw in degrees); call at most once. */
tm_db_status_t tm_db_writer_set_views(tm_db_writer_t *w, const float *yaw, uint32_t n);
/* The canonical skeleton: n must be TM_DB_POSE_JOINTS; parents[j] < j or −1. */
tm_db_status_t tm_db_writer_set_skeleton(tm_db_writer_t *w, const char *const *names,
                                      const int *parents, uint32_t n);
tm_db_status_t tm_db_writer_add_clip(tm_db_writer_t *w, const tm_db_clip_in_t *clip,
                                  uint32_t *out_index);
/* A mapped clip as writer input (merging databases). */
void tm_db_clip_to_input(const tm_db_clip_t *c, tm_db_clip_in_t *in);
/* The same with clip flags (TM_DB_CLIP_MIRRORED). */
tm_db_status_t tm_db_writer_add_clip_flags(tm_db_writer_t *w, const tm_db_clip_in_t *clip,
                                        uint32_t flags, uint32_t *out_index);
/* darkness: 300×300, 0 = paper .. 255 = ink (stored with 16 levels).
 * Patches whose sketches are TM_MINHASH_EMPTY are skipped. */
tm_db_status_t tm_db_writer_add_image(tm_db_writer_t *w, const tm_db_image_in_t *img,
                                   const uint8_t *darkness,
                                   const tm_db_patch_t *patches, uint32_t patch_count,
                                   uint32_t *out_id);
/* Appends every image of src (records, edge images, postings) and, unless
 * share_clips, its clips, rebasing image ids, clip indices and string
 * offsets.  With share_clips the images' clip indices are kept: src must
 * have exactly the clips already added (a shard built with --shard).
 * Strings are interned in src's table order, so appending the shards of a
 * build in order gives the direct build's string table. */
tm_db_status_t tm_db_writer_append_db(tm_db_writer_t *w, const tm_db_t *src, int share_clips);

/* Lays the file out, writes it and frees w (also on failure; the message is
 * copied to msg when msg is not NULL). */
tm_db_status_t tm_db_writer_finish(tm_db_writer_t *w, char *msg, size_t msg_len);
/* Frees w and removes the partial output. */
void tm_db_writer_abort(tm_db_writer_t *w);

#endif
