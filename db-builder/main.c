/* main.c — tracemove-db, the offline tool that builds the hint database
 * (design §2, §5).
 *
 *   tracemove-db build -o FILE [sources] [options]   (see usage())
 *   tracemove-db merge -o FILE SHARD...  combine databases (shards) in order
 *   tracemove-db info FILE      describe a database
 *   tracemove-db verify FILE    validate it completely (exit 0 = good)
 *
 * The format is db-builder/FORMAT.md; the code that reads it is
 * app/shadow/hintdb*.c, shared with the app, and app/io/hintdb_writer.c
 * writes it.  Depends on app/ (libtmcore), libpng,
 * zlib. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "build.h"
#include "shadow/hintdb.h"
#include "io/hintdb_writer.h"
#include "io/motion_prep.h"
#include "png_io.h"
#include "tm_config.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: tracemove-db build -o FILE [sources]... [options]\n"
        "       tracemove-db merge -o FILE SHARD...\n"
        "       tracemove-db info FILE\n"
        "       tracemove-db verify FILE\n"
        "       tracemove-db dump FILE INDEX OUT.png [--pose]   write one figure as a PNG\n"
        "sources (any number, in order):\n"
        "  --edges DIR              a folder of edge-image PNGs (dark edges on white; fitted to 300x300)\n"
        "  --bvh FILE[:LABEL[:T0:T1]]  a motion-capture clip, e.g. 01_03.bvh:walk:0:2.5 (seconds; T1 may be end,\n"
        "                           T0 auto: after a prepended T-pose and a standing start)\n"
        "  --3d FILE[:LABEL]        a clip in the TraceMove authors' planar format (walk.3d)\n"
        "  --clips FILE             a list of clips, one \"PATH LABEL T0 T1 [NAME]\" a line, # comments\n"
        "  --mocap-index FILE       every clip of a motion index (tab-separated, \"file\" and \"label\" columns,\n"
        "                           e.g. ../shared/data/mocap/index.tsv), each whole from T0 auto\n"
        "  --video FILE             figures cut from a video with OpenCV (when built with it)\n"
        "options:\n"
        "  --mannequins             render mannequin figures from every 3D clip\n"
        "  --mannequin-step N       every Nth animation frame (default 2)\n"
        "  --mannequin-views LIST   yaw degrees, e.g. 90,270 (default: every clip view)\n"
        "  --mannequin-thin PX      skip a frame whose pose moved less than PX pixels (default 2; 0 = off)\n"
        "  --distinct-poses PX      keep a pose only when it differs by PX pixels (mean joint distance) from\n"
        "                           every pose kept so far of its source and view (e.g. 6; default 0 = off)\n"
        "  --person-only            image folders: keep only the person's edges, found against the room in\n"
        "                           the other frames of its sequence (SUBJECT-SEQ-FRAME.png; needs OpenCV)\n"
        "  --stick-figures          also draw every mannequin pose as a stick figure (bones, head circle)\n"
        "  --mirror                 also index every figure mirrored left-right\n"
        "  --thin T                 drop an image or video figure whose 30x30 thumbnail differs from the\n"
        "                           last kept one of its source by less than T grey levels (e.g. 2)\n"
        "  --limit N                use at most the first N figures of each source\n"
        "  --fps N                  project frame rate of the clips (default %d)\n"
        "  --views N                clip projection views, every 360/N degrees (default %d)\n"
        "  --video-step N           video: look at every Nth frame\n"
        "  -j N, --workers N        worker threads (default: one per CPU); the file does not depend on it\n"
        "  --shard I/N              build only slice I (1..N) of the figures, keeping every clip;\n"
        "                           tracemove-db merge of slices 1..N equals the whole build\n"
        "  --run-pairs N            postings sorted in memory per table before spilling (default %u)\n"
        "  -q                       quiet\n", TM_DEFAULT_FPS, TM_MOTION_DEFAULT_VIEWS, TM_DB_WRITER_RUN);
}

static int add_source(tm_build_options_t *o, tm_source_kind_t kind, const char *path)
{
    if (o->source_count == TM_BUILD_MAX_SOURCES) {
        fprintf(stderr, "tracemove-db: at most %d sources.\n", TM_BUILD_MAX_SOURCES);
        return -1;
    }
    o->sources[o->source_count].kind = kind;
    o->sources[o->source_count++].path = path;
    return 0;
}

static int parse_views(tm_build_options_t *o, const char *list)
{
    o->mannequin_view_count = 0;
    const char *p = list;
    while (*p) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || o->mannequin_view_count == TM_MOTION_MAX_VIEWS) return -1;
        o->mannequin_views[o->mannequin_view_count++] = (float)v;
        p = end;
        if (*p == ',') p++;
        else if (*p) return -1;
    }
    return o->mannequin_view_count ? 0 : -1;
}

static int cmd_build(int argc, char **argv)
{
    tm_build_options_t o;
    memset(&o, 0, sizeof o);
    o.fps = TM_DEFAULT_FPS;
    o.mannequin_step = 2;
    o.mannequin_thin = 2.0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        int bad = 0;
        if (!strcmp(a, "-o") && more) o.out_path = argv[++i];
        else if (!strcmp(a, "--edges") && more) bad = add_source(&o, TM_SOURCE_EDGES, argv[++i]);
        else if (!strcmp(a, "--bvh") && more) bad = add_source(&o, TM_SOURCE_BVH, argv[++i]);
        else if (!strcmp(a, "--3d") && more) bad = add_source(&o, TM_SOURCE_PLANAR, argv[++i]);
        else if (!strcmp(a, "--clips") && more) bad = add_source(&o, TM_SOURCE_CLIPS, argv[++i]);
        else if (!strcmp(a, "--mocap-index") && more) bad = add_source(&o, TM_SOURCE_INDEX, argv[++i]);
        else if (!strcmp(a, "--video") && more) bad = add_source(&o, TM_SOURCE_VIDEO, argv[++i]);
        else if (!strcmp(a, "--mannequins")) o.mannequins = 1;
        else if (!strcmp(a, "--mannequin-step") && more) o.mannequin_step = atoi(argv[++i]);
        else if (!strcmp(a, "--mannequin-views") && more) bad = parse_views(&o, argv[++i]);
        else if (!strcmp(a, "--mannequin-thin") && more) o.mannequin_thin = atof(argv[++i]);
        else if (!strcmp(a, "--distinct-poses") && more) o.distinct_poses = atof(argv[++i]);
        else if (!strcmp(a, "--stick-figures")) o.stick_figures = 1;
        else if (!strcmp(a, "--person-only")) o.person_only = 1;
        else if (!strcmp(a, "--mirror")) o.mirror = 1;
        else if (!strcmp(a, "--thin") && more) o.thin = atof(argv[++i]);
        else if (!strcmp(a, "--limit") && more) o.limit = atoi(argv[++i]);
        else if (!strcmp(a, "--fps") && more) o.fps = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "--views") && more) o.views = atoi(argv[++i]);
        else if (!strcmp(a, "--video-step") && more) o.video_step = atoi(argv[++i]);
        else if (!strcmp(a, "--run-pairs") && more) o.run_pairs = (unsigned)atoi(argv[++i]);
        else if ((!strcmp(a, "-j") || !strcmp(a, "--workers")) && more) o.workers = atoi(argv[++i]);
        else if (!strcmp(a, "--shard") && more) {
            if (sscanf(argv[++i], "%d/%d", &o.shard_index, &o.shard_count) != 2 || o.shard_count < 1 ||
                o.shard_index < 1 || o.shard_index > o.shard_count) bad = 1;
            o.shard_index--;
        } else if (!strcmp(a, "-q")) o.quiet = 1;
        else bad = 1;
        if (bad) {
            fprintf(stderr, "tracemove-db build: unknown, incomplete or bad option %s%s%s.\n", a,
                    more && a[0] == '-' ? " " : "", more && a[0] == '-' ? argv[i] : "");
            usage(stderr);
            return 2;
        }
    }
    if (!o.out_path) {
        fprintf(stderr, "tracemove-db build: say where to write the database with -o FILE.\n");
        return 2;
    }
    if (o.views < 0 || o.views > TM_MOTION_MAX_VIEWS || o.mannequin_step < 0 || o.workers < 0) {
        fprintf(stderr, "tracemove-db build: --views is 1..%d, --mannequin-step and -j are positive.\n",
                TM_MOTION_MAX_VIEWS);
        return 2;
    }
    return build_run(&o);
}

static int cmd_merge(int argc, char **argv)
{
    const char *out = NULL;
    const char **in = calloc((size_t)argc + 1, sizeof *in);
    int n = 0, quiet = 0;
    if (!in) return 1;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "-q")) quiet = 1;
        else in[n++] = argv[i];
    }
    if (!out || n == 0) {
        fprintf(stderr, "tracemove-db merge: usage: tracemove-db merge -o FILE SHARD...\n");
        free(in);
        return 2;
    }
    int rc = build_merge(out, in, n, quiet);
    free(in);
    return rc;
}

static int db_open_or_say(tm_db_t *db, const char *path)
{
    if (tm_db_open(db, path, NULL) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", tm_db_message(db));
        return -1;
    }
    return 0;
}

/* Group part of a source string: the folder of an image file
 * ("tracemove-edges/ml-00_2-001.png"), or all of it for figures made from
 * a clip or a video ("mannequin/01_03"), which name no file. */
static int source_group_len(const char *s, int whole)
{
    const char *slash = strrchr(s, '/');
    if (whole) return (int)strlen(s);
    return slash ? (int)(slash - s) : 0;
}

/* One line per source group (a folder prefix, or a whole name for clips and
 * videos), in order of first appearance, with its image count: the builder
 * interleaves the styles of one pose (mannequin, stick figure), so groups are
 * counted over the whole image list, not as runs. */
typedef struct {
    const char *name;
    int len;
    uint32_t images, posed;
} source_group_t;

static void print_sources(const tm_db_t *db, uint32_t n)
{
    source_group_t *g = calloc(n ? n : 1, sizeof *g);
    uint32_t groups = 0;
    if (!g) {
        printf("  (sources not listed: out of memory)\n");
        return;
    }
    for (uint32_t i = 0; i < n; i++) {
        tm_db_image_t m;
        tm_db_image_get(db, i, &m);
        int whole = m.clip != TM_DB_NO_CLIP || !strncmp(m.source, "video/", 6);
        int gl = source_group_len(m.source, whole);
        uint32_t k = 0;
        /* the last group first: consecutive images usually share one */
        if (groups && g[groups - 1].len == gl && !strncmp(g[groups - 1].name, m.source, (size_t)gl))
            k = groups - 1;
        else
            for (; k < groups; k++)
                if (g[k].len == gl && !strncmp(g[k].name, m.source, (size_t)gl)) break;
        if (k == groups) g[groups++] = (source_group_t){ m.source, gl, 0, 0 };
        g[k].images++;
        g[k].posed += m.pose_known;
    }
    for (uint32_t k = 0; k < groups; k++)
        printf("  source %.*s: %u images%s\n", g[k].len ? g[k].len : 6,
               g[k].len ? g[k].name : "(none)", g[k].images,
               g[k].posed == g[k].images ? " (with poses)" : "");
    free(g);
}

static int cmd_info(const char *path)
{
    tm_db_t db;
    if (db_open_or_say(&db, path)) return 1;
    const tm_db_header_t *h = db.header;
    printf("%s: TraceMove hint database, format version %u, %llu bytes\n", path, h->version,
           (unsigned long long)h->file_size);
    printf("parameters: image %ux%u, patch %u, stride %u (database) / %u (query), "
           "BICE %ux%ux%u = %u bits, top %u set, variant %u, blank < %u.%u%% / %u.%u%%\n",
           h->image_size, h->image_size, h->patch_size, h->db_stride, h->query_stride,
           h->desc_across, h->desc_along, h->desc_orient, h->desc_bits, h->desc_set_bits, h->desc_variant,
           h->blank_db_permille / 10, h->blank_db_permille % 10,
           h->blank_query_permille / 10, h->blank_query_permille % 10);
    printf("min-hash: n = %u sketches of k = %u, seed 0x%016llx; frame rate %u fps\n",
           h->sketch_n, h->sketch_k, (unsigned long long)h->minhash_seed, h->fps);
    printf("views: %u", h->view_count);
    for (uint32_t v = 0; v < h->view_count; v++) printf("%s%g°", v ? ", " : " (", tm_db_view_yaw(&db, v));
    printf("%s\n", h->view_count ? ")" : "");
    uint32_t jc = tm_db_joint_count(&db);
    printf("skeleton: %u joints", jc);
    for (uint32_t j = 0; j < jc; j++)
        printf("%s%s<%d", j ? ", " : " (", tm_db_joint_name(&db, j), tm_db_joint_parent(&db, j));
    printf("%s\n", jc ? ")" : "");

    uint32_t n = tm_db_image_count(&db), mirrored = 0, posed = 0;
    uint64_t patches = 0;
    for (uint32_t i = 0; i < n; i++) {
        tm_db_image_t m;
        tm_db_image_get(&db, i, &m);
        mirrored += m.mirrored;
        posed += m.pose_known;
        patches += m.patch_count;
    }
    printf("images: %u (%u mirrored, %u with a known pose), %llu indexed patches\n",
           n, mirrored, posed, (unsigned long long)patches);
    print_sources(&db, n);
    uint32_t cc = tm_db_clip_count(&db);
    printf("clips: %u, labels:", cc);
    uint32_t nl = tm_db_label_count(&db);
    for (uint32_t l = 0; l < nl; l++) printf(" %s", tm_db_label_name(&db, l));
    printf("\n");
    for (uint32_t c = 0; c < cc; c++) {
        tm_db_clip_t cl;
        tm_db_clip_get(&db, c, &cl);
        printf("  %s [%s]: %u frames at %g fps, %u views, %u joints%s\n", cl.name, cl.label,
               cl.frame_count, cl.fps, cl.view_count, cl.joint_count, cl.mirrored ? ", mirrored" : "");
    }
    printf("sketch tables:\n");
    for (int t = 0; t < TM_MINHASH_N; t++) {
        const tm_db_table_t *tb = &db.tables[t];
        uint32_t longest = 0;
        for (uint32_t k = 0; k < tb->key_count; k++) {
            uint32_t l = tb->starts[k + 1] - tb->starts[k];
            if (l > longest) longest = l;
        }
        printf("  table %2d: %7u keys, %8u postings (longest list %u), directory 2^%u\n", t,
               tb->key_count, tb->posting_count, longest, tb->dir_bits);
    }
    printf("sections:\n");
    for (uint32_t s = 0; s < h->section_count; s++) {
        const tm_db_section_t *sec = &db.sections[s];
        printf("  %2u %-12s", s, tm_db_section_name(sec->kind));
        if (sec->kind == TM_DB_SEC_SKETCH) printf(" %2u", sec->index); else printf("   ");
        printf(" offset %10llu size %10llu crc %08x ok\n", (unsigned long long)sec->offset,
               (unsigned long long)sec->size, sec->crc);
    }
    /* bytes a figure by kind of section (the sketch tables together) */
    if (h->image_count) {
        uint64_t by_kind[TM_DB_SEC_KIND_MAX + 1] = { 0 }, other = 0;
        for (uint32_t s = 0; s < h->section_count; s++) {
            const tm_db_section_t *sec = &db.sections[s];
            if (sec->kind <= TM_DB_SEC_KIND_MAX) by_kind[sec->kind] += sec->size; else other += sec->size;
        }
        printf("bytes a figure: %.0f in all;", (double)db.size / h->image_count);
        for (uint32_t k = 1; k <= TM_DB_SEC_KIND_MAX; k++)
            if (by_kind[k] * 100 >= db.size)      /* the sections of 1 % or more */
                printf(" %s %.0f", k == TM_DB_SEC_SKETCH ? "sketch tables" : tm_db_section_name(k),
                       (double)by_kind[k] / h->image_count);
        if (other) printf(", optional %.0f", (double)other / h->image_count);
        printf("\n");
    }
    printf("all CRCs ok\n");
    tm_db_close(&db);
    return 0;
}

/* Writes image i of a database as a PNG (dark edges on white), with its
 * pose drawn as small grey crosses when asked: to look at figures. */
static int cmd_dump(const char *path, const char *index, const char *out, int draw_pose)
{
    tm_db_t db;
    if (db_open_or_say(&db, path)) return 1;
    char *end;
    errno = 0;
    unsigned long li = strtoul(index, &end, 10);
    if (index[0] < '0' || index[0] > '9' || *end || errno || li > UINT32_MAX) {
        fprintf(stderr, "tracemove-db dump: the image number \"%s\" is not a whole number from 0 up.\n", index);
        tm_db_close(&db);
        return 2;
    }
    uint32_t i = (uint32_t)li;
    static uint8_t img[TM_EDGE_PIXELS];
    tm_db_image_t m;
    if (tm_db_image_get(&db, i, &m) || tm_db_image_edges(&db, i, img)) {
        fprintf(stderr, "tracemove-db: %s has no image %u (it has %u).\n", path, i, tm_db_image_count(&db));
        tm_db_close(&db);
        return 1;
    }
    for (int k = 0; k < TM_EDGE_PIXELS; k++) img[k] = (uint8_t)(255 - img[k]);
    if (draw_pose && m.pose_known)
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++)
            for (int d = -3; d <= 3; d++) {
                int x = (int)m.pose[j][0], y = (int)m.pose[j][1];
                if (x + d >= 0 && x + d < TM_EDGE_SIZE && y >= 0 && y < TM_EDGE_SIZE) img[y * TM_EDGE_SIZE + x + d] = 128;
                if (y + d >= 0 && y + d < TM_EDGE_SIZE && x >= 0 && x < TM_EDGE_SIZE) img[(y + d) * TM_EDGE_SIZE + x] = 128;
            }
    int rc = png_io_write_grey(out, img, TM_EDGE_SIZE, TM_EDGE_SIZE);
    if (rc) fprintf(stderr, "tracemove-db: %s cannot be written.\n", out);
    else printf("%s: image %u of %s (%s, clip %d, frame %u, view %u%s)\n", out, i, path, m.source,
                m.clip == TM_DB_NO_CLIP ? -1 : (int)m.clip, m.frame, m.view, m.mirrored ? ", mirrored" : "");
    tm_db_close(&db);
    return rc ? 1 : 0;
}

static int cmd_verify(const char *path)
{
    tm_db_t db;
    if (db_open_or_say(&db, path)) return 1;
    static uint8_t img[TM_EDGE_PIXELS];
    uint32_t n = tm_db_image_count(&db);
    for (uint32_t i = 0; i < n; i++)
        if (tm_db_image_edges(&db, i, img) != 0) {
            fprintf(stderr, "tracemove-db: %s has a damaged edge image %u.\n", path, i);
            tm_db_close(&db);
            return 1;
        }
    uint64_t postings = 0;
    for (int t = 0; t < TM_MINHASH_N; t++) postings += db.tables[t].posting_count;
    printf("%s: ok (%u images, %u clips, %llu postings; header, %u sections and all CRCs valid)\n",
           path, n, tm_db_clip_count(&db), (unsigned long long)postings, db.header->section_count);
    tm_db_close(&db);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(stderr); return 2; }
    const char *cmd = argv[1];
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) { usage(stdout); return 0; }
    if (!strcmp(cmd, "build")) return cmd_build(argc - 2, argv + 2);
    if (!strcmp(cmd, "merge")) return cmd_merge(argc - 2, argv + 2);
    if (!strcmp(cmd, "info") && argc == 3) return cmd_info(argv[2]);
    if (!strcmp(cmd, "verify") && argc == 3) return cmd_verify(argv[2]);
    if (!strcmp(cmd, "dump") && (argc == 5 || argc == 6))
        return cmd_dump(argv[2], argv[3], argv[4], argc == 6 && !strcmp(argv[5], "--pose"));
    usage(stderr);
    return 2;
}
