/* cli.c — the headless commands of the tracemove program, for tests,
 * evaluations and operators:
 *
 *   tracemove hint --db FILE --sketch FILE [--line N] [--out hint.png] [--shadow FILE.png]
 *                  [--json] [--paper] [--any-offset]
 *       the static pose hint for a drawing: a PNG (dark strokes on light),
 *       an SVG path file, a Quick, Draw! ndjson line, or an evemu recording
 *       of a pen session (played on a 600×600 pen area);
 *   tracemove predict --db FILE --motion NAME --skeleton FILE [--frames N] [--travel] [--paper]
 *       the moving hint's next skeletons, as JSON (--paper: the paper's
 *       Algorithm 1 instead of the default angle change from the drawing);
 *   tracemove animate --session FILE --frames N --out DIR [--db FILE] [--motion NAME] [--travel]
 *       the session's current frame (with its marked skeleton) animated N
 *       frames ahead, each written as DIR/frame-NNN.png;
 *   tracemove guess --db FILE --sketch FILE [--line N] [--out FILE.json]
 *       the skeleton guessed from a drawing (read as hint reads it), with
 *       the hint's pose as prior, in the format predict --skeleton reads.
 *
 *       --out draws the drawing over its tinted shadow at 600×600; --shadow
 *       writes the shadow alone, dark on white, in the query's frame (a PNG
 *       sketch's own size, else the 300×300 query image), for
 *       ../shared/tools/shadow-metrics; --any-offset votes at every
 *       translation (the unbounded variant, for comparison).
 *
 * One process, one job: these may allocate (they are not the station's
 * loop).  Every error is one sentence naming the file. */
#include "cli.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cpu/cpu_features.h"
#include "motion/animate.h"
#include "motion/guess.h"
#include "doc/doc.h"
#include "doc/export.h"
#include "shadow/hintdb.h"
#include "motion/moving_hint.h"
#include "draw/render.h"
#include "replay/input_replay.h"
#include "doc/session.h"
#include "io/sketchfile.h"
#include "io/skelfile.h"
#include "shadow/static_hint.h"

static tm_doc_t doc;
static tm_db_t db;
static tm_static_hint_t hint;
static tm_animate_t anim;
static tm_session_scratch_t io;
static uint8_t grey[TM_STATIC_HINT_PIXELS];
static int png_w, png_h;                 /* a PNG sketch's size */
static tm_guess_t guess;

static const char *opt_value(int argc, char **argv, const char *name)
{
    for (int i = 0; i + 1 < argc; i++)
        if (!strcmp(argv[i], name)) return argv[i + 1];
    return NULL;
}

static int opt_flag(int argc, char **argv, const char *name)
{
    for (int i = 0; i < argc; i++)
        if (!strcmp(argv[i], name)) return 1;
    return 0;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && !strcasecmp(s + a - b, suffix);
}

static char *read_all(const char *path, size_t *n, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) { snprintf(err, errlen, "The file %s cannot be read.", path); return NULL; }
    char *buf = malloc(TM_SKETCH_MAX_BYTES + 1);
    *n = buf ? fread(buf, 1, TM_SKETCH_MAX_BYTES + 1, f) : 0;
    fclose(f);
    if (!buf || *n > TM_SKETCH_MAX_BYTES) {
        free(buf);
        snprintf(err, errlen, "The file %s is larger than %u bytes.", path, TM_SKETCH_MAX_BYTES);
        return NULL;
    }
    return buf;
}

static int open_db(const char *path)
{
    if (!path) { fprintf(stderr, "tracemove: --db FILE is needed.\n"); return -1; }
    if (tm_db_open_ex(&db, path, NULL, tm_cpu_has_crc32() ? TM_DB_OPEN_CRC_ARMV8 : 0u) != TM_DB_OK) {
        fprintf(stderr, "tracemove: %s\n", tm_db_message(&db));
        return -1;
    }
    return 0;
}

/* ---- sketches ------------------------------------------------------------- */
/* A PNG sketch goes straight to the 300×300 query image (255 = paper). */
static int load_png_query(const char *path, char *err, size_t errlen)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) {
        snprintf(err, errlen, "The sketch %s is not a readable PNG.", path);
        return -1;
    }
    if (img.width < 8 || img.height < 8 || img.width > 8192 || img.height > 8192) {
        png_image_free(&img);
        snprintf(err, errlen, "The sketch %s is %ux%u pixels; 8 to 8192 on a side is read.", path, img.width, img.height);
        return -1;
    }
    img.format = PNG_FORMAT_GRAY;
    uint8_t *px = malloc(PNG_IMAGE_SIZE(img));
    if (!px || !png_image_finish_read(&img, NULL, px, 0, NULL)) {
        free(px);
        snprintf(err, errlen, "The sketch %s could not be decoded.", path);
        return -1;
    }
    /* fit the square around the image's centre, area-averaged */
    int w = (int)img.width, h = (int)img.height, side = w > h ? w : h;
    png_w = w;
    png_h = h;
    for (int y = 0; y < TM_STATIC_HINT_SIZE; y++)
        for (int x = 0; x < TM_STATIC_HINT_SIZE; x++) {
            int sx0 = x * side / TM_STATIC_HINT_SIZE - (side - w) / 2, sx1 = (x + 1) * side / TM_STATIC_HINT_SIZE - (side - w) / 2;
            int sy0 = y * side / TM_STATIC_HINT_SIZE - (side - h) / 2, sy1 = (y + 1) * side / TM_STATIC_HINT_SIZE - (side - h) / 2;
            long sum = 0, cnt = 0;
            for (int sy = sy0; sy < (sy1 > sy0 ? sy1 : sy0 + 1); sy++)
                for (int sx = sx0; sx < (sx1 > sx0 ? sx1 : sx0 + 1); sx++) {
                    sum += sx >= 0 && sy >= 0 && sx < w && sy < h ? px[(size_t)sy * w + sx] : 255;
                    cnt++;
                }
            grey[y * TM_STATIC_HINT_SIZE + x] = (uint8_t)(sum / cnt);
        }
    free(px);
    return 0;
}

/* The shadow alone, dark on white (grey 255 − shadow), in the frame of
 * the query: a PNG sketch's pixels map into the 300×300 square as
 * load_png_query fits them, so each is read back at its square pixel. */
static int write_shadow(const char *path, const uint8_t *h, int is_png)
{
    int w = is_png ? png_w : TM_STATIC_HINT_SIZE, ht = is_png ? png_h : TM_STATIC_HINT_SIZE;
    int side = w > ht ? w : ht;
    uint32_t *px = malloc((size_t)w * ht * sizeof *px);
    if (!px) return -1;
    for (int y = 0; y < ht; y++)
        for (int x = 0; x < w; x++) {
            int qx = (x + (side - w) / 2) * TM_STATIC_HINT_SIZE / side, qy = (y + (side - ht) / 2) * TM_STATIC_HINT_SIZE / side;
            unsigned g = 255u - (h ? h[qy * TM_STATIC_HINT_SIZE + qx] : 0u);
            px[(size_t)y * w + x] = g << 16 | g << 8 | g;
        }
    int rc = tm_export_png_file(path, px, w, ht);
    free(px);
    return rc;
}

/* s as a JSON string: quotes, backslashes and control bytes escaped. */
static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

/* An evemu recording as drawn on a 600×600 pen area (the document). */
static int load_evemu(const char *path, char *err, size_t errlen)
{
    tm_pen_map_t map;
    tm_pen_map_default(&map, (int)TM_DOC_SIZE, (int)TM_DOC_SIZE);
    tm_replay_t *r;
    if (tm_replay_open(&r, path, &map, err, errlen) != 0) return -1;
    static tm_event_t evs[4096];
    /* played in 8 ms steps like a display loop, skipping idle time to the
     * next event, on a 64-bit clock: a gap of weeks neither wraps the
     * 32-bit millisecond clock nor takes weeks of steps */
    uint64_t t = 0;
    int strokes = 0, erasing = 0;
    for (; !tm_replay_done(r); t = t + 8 > UINT32_MAX ? UINT32_MAX : t + 8) {
        if (t < tm_replay_next_ms(r)) t = tm_replay_next_ms(r);
        int n = tm_replay_poll(r, (uint32_t)t, evs, 4096);
        for (int i = 0; i < n; i++) {
            const tm_event_t *e = &evs[i];
            tm_sample_t s = { e->x, e->y, e->pressure, e->time_ms };
            int added;
            tm_stroke_id_t id;
            float bb[4];
            tm_doc_status_t st;
            if (e->type == TM_EV_PEN_DOWN) {
                erasing = e->tool == TM_DEVICE_TOOL_ERASER;
                if (erasing) { tm_doc_erase_begin(&doc); tm_doc_erase_at(&doc, s.x, s.y, TM_ERASER_RADIUS, bb, &st); }
                else tm_doc_draw_begin(&doc, s, TM_INK_WIDTH);
            } else if (e->type == TM_EV_PEN_MOVE) {
                if (erasing) tm_doc_erase_at(&doc, s.x, s.y, TM_ERASER_RADIUS, bb, &st);
                else tm_doc_draw_add(&doc, s, &added);
            } else if (e->type == TM_EV_PEN_UP) {
                if (erasing) tm_doc_erase_end(&doc);
                else if (tm_doc_draw_end(&doc, &id) == TM_DOC_OK && id) strokes++;
                erasing = 0;
            }
        }
    }
    tm_replay_close(r);
    if (!tm_doc_frame_at(&doc, doc.cur)->n) {
        snprintf(err, errlen, "The recording %s draws no stroke.", path);
        return -1;
    }
    return strokes;
}

/* Reads a sketch as `tracemove hint` does into the document (strokes) and
 * grey (the 300×300 query image; a PNG goes there directly).  line: the
 * ndjson line (NULL: the first).  0, or −1 with a sentence in err. */
static int load_sketch(const char *sketch, const char *line, char *err, size_t errlen)
{
    tm_doc_init(&doc);
    int is_png = ends_with(sketch, ".png");
    int rc = 0;
    if (is_png) rc = load_png_query(sketch, err, errlen);
    else if (ends_with(sketch, ".svg")) {
        size_t n;
        char *data = read_all(sketch, &n, err, errlen);
        rc = data ? tm_sketch_parse_svg(&doc, data, n, sketch, err, errlen) : -1;
        free(data);
    } else if (ends_with(sketch, ".ndjson") || ends_with(sketch, ".json")) {
        size_t n;
        char *data = read_all(sketch, &n, err, errlen);
        rc = data ? tm_sketch_parse_ndjson(&doc, data, n, line ? atoi(line) : 0, sketch, err, errlen) : -1;
        free(data);
    } else if (ends_with(sketch, ".evemu") || ends_with(sketch, ".rec")) {
        rc = load_evemu(sketch, err, errlen);
    } else {
        snprintf(err, errlen, "The sketch %s is not a .png, .svg, .ndjson or .evemu file.", sketch);
        rc = -1;
    }
    if (rc < 0) return -1;
    if (!is_png) tm_static_hint_render_query(&doc, tm_doc_frame_at(&doc, doc.cur), grey);
    return 0;
}

/* ---- tracemove hint ----------------------------------------------------------- */
static int cmd_hint(int argc, char **argv)
{
    const char *sketch = opt_value(argc, argv, "--sketch"), *out = opt_value(argc, argv, "--out");
    const char *line = opt_value(argc, argv, "--line");
    char err[700];
    if (!sketch) { fprintf(stderr, "tracemove hint: --sketch FILE is needed.\n"); return 2; }
    if (open_db(opt_value(argc, argv, "--db")) != 0) return 1;
    int is_png = ends_with(sketch, ".png");
    if (load_sketch(sketch, line, err, sizeof err) < 0) { fprintf(stderr, "tracemove: %s\n", err); return 1; }

    tm_static_hint_params_t params;
    tm_static_hint_params_default(&params);
    if (opt_flag(argc, argv, "--paper")) params.flags |= TM_STATIC_HINT_FLAG_PAPER;
    if (opt_flag(argc, argv, "--any-offset")) params.flags |= TM_STATIC_HINT_FLAG_ANY_OFFSET;
    if (tm_static_hint_init(&hint, &db, &params) != TM_STATIC_HINT_OK) {
        fprintf(stderr, "tracemove: the hint engine cannot use %s.\n", opt_value(argc, argv, "--db"));
        return 1;
    }
    tm_static_hint_begin_update(&hint, grey, (tm_box_t){ 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE });
    tm_static_hint_finish(&hint);
    const uint8_t *h = tm_static_hint_image(&hint);
    const tm_static_hint_match_t *top;
    int nt = tm_static_hint_top(&hint, &top);

    if (opt_flag(argc, argv, "--json")) {
        printf("{\"sketch\": ");
        json_string(stdout, sketch);
        printf(", \"status\": %d, \"matches\": [", (int)tm_static_hint_status(&hint));
        for (int i = 0; i < nt; i++) {
            tm_db_image_t im;
            tm_db_image_get(&db, top[i].image, &im);
            printf("%s\n  {\"image\": %u, \"source\": ", i ? "," : "", top[i].image);
            json_string(stdout, im.source ? im.source : "");
            printf(", \"score\": %d, \"translation\": [%d, %d], "
                   "\"aligned\": [%d, %d], \"align_score\": %.3f, \"weight\": %.3f, \"pose_known\": %u}",
                   top[i].score, top[i].tx, top[i].ty,
                   top[i].ax, top[i].ay, (double)top[i].align_score, (double)top[i].weight, im.pose_known);
        }
        float pose[TM_DB_POSE_JOINTS][2];
        if (tm_static_hint_pose(&hint, pose) > 0) {
            printf("],\n \"pose\": {");
            for (int j = 0; j < TM_DB_POSE_JOINTS; j++)
                printf("%s\"%s\": [%.1f, %.1f]", j ? ", " : "", tm_skeleton_joint_id(j), (double)pose[j][0], (double)pose[j][1]);
            printf("}}\n");
        } else {
            printf("]}\n");
        }
    }
    if (out) {
        /* the drawing over its faint tinted shadow, at 600×600 */
        const int S = 600;
        static uint32_t px[600 * 600];
        static uint8_t mask[600 * 600];
        tm_image_t img = { px, S, S, S };
        for (int y = 0; y < S; y++)
            for (int x = 0; x < S; x++) {
                unsigned v = h ? h[(y / 2) * TM_STATIC_HINT_SIZE + x / 2] : 0;
                uint32_t c = tm_render_blend(0xffffffu, 0x3f6fb0u, (v * 140) / 255);
                if (is_png) {
                    unsigned g = grey[(y / 2) * TM_STATIC_HINT_SIZE + x / 2];
                    c = tm_render_blend(c, 0x1b1b1fu, 255 - g);
                }
                px[y * S + x] = c;
            }
        if (!is_png) {
            tm_xform_t xf = { (float)S / TM_DOC_SIZE, 0, 0 };
            tm_render_frame_strokes(&img, mask, &doc, tm_doc_frame_at(&doc, doc.cur), xf,
                                    (tm_rect_t){ 0, 0, S, S }, 0x1b1b1fu, 255);
        }
        if (tm_export_png_file(out, px, S, S) != 0) {
            fprintf(stderr, "tracemove: could not write %s.\n", out);
            return 1;
        }
    }
    const char *shadow = opt_value(argc, argv, "--shadow");
    if (shadow && write_shadow(shadow, h, is_png) != 0) {
        fprintf(stderr, "tracemove: could not write %s.\n", shadow);
        return 1;
    }
    if (!h) fprintf(stderr, "tracemove: no figure in the database matches %s.\n", sketch);
    return 0;
}

/* ---- tracemove predict ---------------------------------------------------------- */
static int cmd_predict(int argc, char **argv)
{
    const char *motion = opt_value(argc, argv, "--motion"), *skel = opt_value(argc, argv, "--skeleton");
    const char *frames = opt_value(argc, argv, "--frames");
    int n = frames ? atoi(frames) : 1;
    char err[600];
    if (!motion || !skel) { fprintf(stderr, "tracemove predict: --motion NAME and --skeleton FILE are needed.\n"); return 2; }
    if (n < 1 || n > TM_MOVING_HINT_PREDICT_MAX) { fprintf(stderr, "tracemove predict: --frames takes 1 to %d.\n", TM_MOVING_HINT_PREDICT_MAX); return 2; }
    if (open_db(opt_value(argc, argv, "--db")) != 0) return 1;
    tm_animate_init(&anim, &db);
    tm_sketch_skeleton_t sk;
    if (tm_skelfile_load(skel, &sk, err, sizeof err) != TM_SKELFILE_OK) { fprintf(stderr, "tracemove: %s\n", err); return 1; }
    tm_moving_match_t m;
    tm_moving_hint_status_t st = tm_moving_hint_match(&anim.set, motion, &sk, &m);
    if (st != TM_MOVING_HINT_OK) {
        fprintf(stderr, "tracemove: %s (motions in %s:", tm_moving_hint_status_text(st), opt_value(argc, argv, "--db"));
        for (int l = 0; l < anim.n_labels; l++) fprintf(stderr, " %s", anim.labels[l]);
        fprintf(stderr, ")\n");
        return 1;
    }
    tm_moving_hint_options_t opt = { opt_flag(argc, argv, "--travel"), TM_MOVING_HINT_END_STOP,
                            opt_flag(argc, argv, "--paper") ? TM_MOVING_HINT_METHOD_PAPER : TM_MOVING_HINT_METHOD_ANGLE };
    int k = tm_moving_hint_predict(&anim.set, &m, &sk, &opt, n, anim.scratch);
    const tm_motion_ref_t *c = &anim.clips[m.clip];
    fprintf(stdout, "{\"match\": {\"clip\": ");
    json_string(stdout, c->name);
    fprintf(stdout, ", \"label\": ");
    json_string(stdout, c->label);
    fprintf(stdout, ", \"frame\": %d, \"view\": \"%s\", \"yaw\": %.0f, "
                    "\"mirrored\": %d, \"facing\": \"%s\", \"cost\": %.4f, \"drawn_view\": \"%s\", \"view_unsure\": %d},\n"
                    " \"prediction\": ",
            m.frame, tm_moving_hint_view_name(m.view_class), (double)m.yaw_deg, c->mirrored,
            m.facing_right ? "right" : "left", (double)m.cost_rel,
            tm_moving_hint_sketch_view_name(m.sketch_view.unsure ? TM_MOVING_HINT_SKETCH_UNSURE : m.sketch_view.view),
            m.view_unsure);
    if (tm_skelfile_write_frames(stdout, anim.scratch, k) != 0) {
        fprintf(stderr, "tracemove predict: the predicted frames of %s could not be written (a joint too far out, "
                        "or the output failed).\n", c->name);
        return 1;
    }
    fprintf(stdout, "}\n");
    return 0;
}

/* ---- tracemove animate ------------------------------------------------------------ */
static int cmd_animate(int argc, char **argv)
{
    const char *session = opt_value(argc, argv, "--session"), *out = opt_value(argc, argv, "--out");
    const char *frames = opt_value(argc, argv, "--frames"), *motion = opt_value(argc, argv, "--motion");
    int n = frames ? atoi(frames) : 4;
    char err[700];
    if (!session || !out) { fprintf(stderr, "tracemove animate: --session FILE and --out DIR are needed.\n"); return 2; }
    if (n < 1 || n > TM_MOVING_HINT_PREDICT_MAX) { fprintf(stderr, "tracemove animate: --frames takes 1 to %d.\n", TM_MOVING_HINT_PREDICT_MAX); return 2; }
    const char *dbp = opt_value(argc, argv, "--db");
    if (!dbp) dbp = "build/default.tmdb";
    if (open_db(dbp) != 0) return 1;
    tm_doc_init(&doc);
    tm_session_status_t ss = tm_session_load(session, &doc, &tm_fs_posix, &io, err, sizeof err);
    if (ss != TM_SESSION_OK) {
        if (ss == TM_SESSION_MISSING) fprintf(stderr, "tracemove: The session file %s does not exist.\n", session);
        else fprintf(stderr, "tracemove: %s\n", err);
        return 1;
    }
    tm_animate_init(&anim, &db);
    for (uint32_t f = 0; f < doc.n_frames; f++) {
        if (!io.skel.has[f]) continue;
        tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&anim, &doc, f);
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            sk->placed[j] = (io.skel.placed[f] >> j) & 1u;
            sk->joints[j][0] = io.skel.joints[f][j][0];
            sk->joints[j][1] = io.skel.joints[f][j][1];
        }
    }
    if (motion) {
        int found = 0;
        for (int l = 0; l < anim.n_labels; l++)
            if (!strcmp(anim.labels[l], motion)) { anim.label = l; found = 1; }
        if (!found) { fprintf(stderr, "tracemove: %s has no motion \"%s\".\n", dbp, motion); return 1; }
    }
    anim.travel = opt_flag(argc, argv, "--travel");
    tm_doc_status_t ds;
    tm_animate_status_t st = tm_animate_next_frames(&anim, &doc, n, &ds, NULL);
    if (st != TM_ANIMATE_OK) { fprintf(stderr, "tracemove: %s\n", tm_animate_status_text(st)); return 1; }
    mkdir(out, 0755);
    static uint32_t px[600 * 600];
    static uint8_t mask[600 * 600];
    tm_image_t img = { px, 600, 600, 600 };
    tm_xform_t xf = { 600.0f / TM_DOC_SIZE, 0, 0 };
    uint32_t first = doc.cur + 1 - (uint32_t)n - 1;
    for (uint32_t k = 0; k <= (uint32_t)n; k++) {
        tm_render_fill(&img, (tm_rect_t){ 0, 0, 600, 600 }, 0xffffffu);
        tm_render_frame_strokes(&img, mask, &doc, tm_doc_frame_at(&doc, first + k), xf, (tm_rect_t){ 0, 0, 600, 600 },
                                0x1b1b1fu, 255);
        char path[1024];
        snprintf(path, sizeof path, "%s/frame-%03u.png", out, k);
        if (tm_export_png_file(path, px, 600, 600) != 0) { fprintf(stderr, "tracemove: could not write %s.\n", path); return 1; }
    }
    printf("%d frames written to %s (frame-000.png is the drawing, frame-001.png … the animation)\n", n + 1, out);
    return 0;
}

/* ---- tracemove guess ------------------------------------------------------------ */
static const char guess_usage[] =
    "usage: tracemove guess --db FILE --sketch FILE [--line N] [--out FILE.json]\n"
    "  Guesses the skeleton of the figure in a drawing: a PNG (dark strokes on light), an SVG\n"
    "  path file, a Quick, Draw! ndjson line (--line N, default the first) or an evemu recording.\n"
    "  The static hint's pose from the database is the prior.  Prints the skeleton as\n"
    "  {\"joints\": {...}} (document units), the file tracemove predict --skeleton reads, to\n"
    "  stdout or to --out; says on stderr which limbs are guesses.\n";

static int cmd_guess(int argc, char **argv)
{
    const char *sketch = opt_value(argc, argv, "--sketch"), *out = opt_value(argc, argv, "--out");
    char err[700];
    if (!sketch) { fprintf(stderr, "tracemove guess: --sketch FILE is needed.\n%s", guess_usage); return 2; }
    if (open_db(opt_value(argc, argv, "--db")) != 0) return 1;
    if (load_sketch(sketch, opt_value(argc, argv, "--line"), err, sizeof err) < 0) {
        fprintf(stderr, "tracemove: %s\n", err);
        return 1;
    }
    float pose[TM_DB_POSE_JOINTS][2];
    int has_pose = 0;
    if (tm_static_hint_init(&hint, &db, NULL) == TM_STATIC_HINT_OK) {
        tm_static_hint_begin_update(&hint, grey, (tm_box_t){ 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE });
        tm_static_hint_finish(&hint);
        has_pose = tm_static_hint_pose(&hint, pose) > 0;
    }
    const float (*prior)[2] = has_pose ? (const float (*)[2])pose : NULL;
    if (ends_with(sketch, ".png")) tm_guess_begin_image(&guess, grey, TM_STATIC_HINT_SIZE, prior);
    else tm_guess_begin(&guess, &doc, doc.cur, prior);
    while (!tm_guess_step(&guess, TM_GUESS_SLICE_UNITS)) {}
    tm_sketch_skeleton_t sk;
    char msg[300];
    tm_guess_status_t st = tm_guess_result(&guess, &sk, msg, sizeof msg);
    fprintf(stderr, "tracemove: %s\n", msg);
    if (st == TM_GUESS_EMPTY) return 1;
    char buf[2048];
    tm_skelfile_format_skeleton(buf, sizeof buf, &sk);
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f || fprintf(f, "%s\n", buf) < 0 || (out && fclose(f) != 0)) {
        fprintf(stderr, "tracemove: could not write %s.\n", out ? out : "the skeleton");
        return 1;
    }
    return 0;
}

/* The subcommands, with the usage `tracemove SUB --help` prints. */
typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *usage;
} cli_command_t;

static const cli_command_t commands[] = {
    { "hint", cmd_hint,
      "usage: tracemove hint --db FILE --sketch FILE [--line N] [--out hint.png] [--shadow FILE.png] [--json] [--paper] [--any-offset]\n"
      "  The static pose hint for a drawing.\n"
      "  --db       the hint database (.tmdb)\n"
      "  --sketch   the drawing: a PNG (dark strokes on light), an SVG path file,\n"
      "             a Quick, Draw! ndjson file or an evemu recording of a pen session\n"
      "  --line     which line of an ndjson file (default 0)\n"
      "  --out      write the drawing over its tinted shadow as a 600x600 PNG\n"
      "  --shadow   write the shadow alone, dark on white, in the query's frame\n"
      "             (for ../shared/tools/shadow-metrics)\n"
      "  --json     print the matches (image, score, shift) and the blended pose as JSON\n"
      "  --paper    the paper's voting (no rescoring) instead of the default\n"
      "  --any-offset  vote at every translation (the unbounded variant)\n" },
    { "predict", cmd_predict,
      "usage: tracemove predict --db FILE --motion NAME --skeleton FILE [--frames N] [--travel] [--paper]\n"
      "  The moving hint's next skeletons for a marked skeleton, as JSON.\n"
      "  --db        the hint database (.tmdb) holding the motion clips\n"
      "  --motion    a motion the database holds (walk, jump, ...; an unknown one lists them)\n"
      "  --skeleton  a skeleton file: {\"joints\": {\"root\": [x, y], ...}} with every joint\n"
      "  --frames    how many frames ahead (default 1)\n"
      "  --travel    move the root across the page as the capture does (default: in place)\n"
      "  --paper     the paper's Algorithm 1 instead of the default (each drawn bone\n"
      "              turned by the capture's change of angle)\n" },
    { "animate", cmd_animate,
      "usage: tracemove animate --session FILE --frames N --out DIR [--db FILE] [--motion NAME] [--travel]\n"
      "  Animates a saved session's current frame (with its marked skeleton) N frames\n"
      "  ahead and writes each as DIR/frame-NNN.png.\n"
      "  --session   the station's session file (.tmsn)\n"
      "  --frames    how many frames (1 and up)\n"
      "  --out       the folder the PNGs are written to (made if missing)\n"
      "  --db        the hint database (default: the station's)\n"
      "  --motion    the motion to follow (default: the database's first)\n"
      "  --travel    move the root across the page as the capture does\n" },
    { "guess", cmd_guess, guess_usage },
};
#define N_COMMANDS ((int)(sizeof commands / sizeof commands[0]))

void tm_cli_print_commands(FILE *out)
{
    fprintf(out, "subcommands (each takes --help):\n");
    for (int i = 0; i < N_COMMANDS; i++) {
        const char *u = commands[i].usage + strlen("usage: ");
        const char *end = strchr(u, '\n');
        fprintf(out, "  %.*s\n", (int)(end - u), u);
    }
}

static int wants_help(int argc, char **argv)
{
    for (int i = 0; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return 1;
    return 0;
}

int tm_cli_main(int argc, char **argv)
{
    if (argc < 2) return -1;
    for (int i = 0; i < N_COMMANDS; i++) {
        if (strcmp(argv[1], commands[i].name)) continue;
        if (wants_help(argc - 2, argv + 2)) {
            fputs(commands[i].usage, stdout);
            return 0;
        }
        return commands[i].run(argc - 2, argv + 2);
    }
    return -1;
}
