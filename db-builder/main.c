/* main.c — tracemove-db, the offline tool that builds the hint database
 * (design §2, §5; issue 3).
 *
 *   tracemove-db build -o FILE [--edges DIR]... [--mirror] [--thin T]
 *                      [--limit N] [--fps N] [-q]
 *   tracemove-db info FILE      describe a database
 *   tracemove-db verify FILE    validate it completely (exit 0 = good)
 *
 * The format is db-builder/FORMAT.md; the code that reads and writes it is
 * app/hintdb.c, shared with the app.  Depends on app/ (libtmcore), libpng,
 * zlib. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "build.h"
#include "hintdb.h"
#include "tm_config.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: tracemove-db build -o FILE [--edges DIR]... [options]\n"
        "       tracemove-db info FILE\n"
        "       tracemove-db verify FILE\n"
        "build options:\n"
        "  --edges DIR   a folder of edge-image PNGs (dark edges on white; fitted to 300x300)\n"
        "  --mirror      also index every figure mirrored left-right\n"
        "  --thin T      drop a figure whose 30x30 thumbnail differs from the last kept one\n"
        "                of its folder by less than T grey levels on average (e.g. 2)\n"
        "  --limit N     at most N images per source\n"
        "  --fps N       project frame rate recorded in the file (default %d)\n"
        "  -q            quiet\n", TM_DEFAULT_FPS);
}

static int cmd_build(int argc, char **argv)
{
    tm_build_options_t o;
    memset(&o, 0, sizeof o);
    o.fps = TM_DEFAULT_FPS;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        if (!strcmp(a, "-o") && more) o.out_path = argv[++i];
        else if (!strcmp(a, "--edges") && more) {
            if (o.source_count == TM_BUILD_MAX_SOURCES) {
                fprintf(stderr, "tracemove-db: at most %d sources.\n", TM_BUILD_MAX_SOURCES);
                return 2;
            }
            o.sources[o.source_count].kind = TM_SOURCE_EDGES;
            o.sources[o.source_count++].path = argv[++i];
        } else if (!strcmp(a, "--mirror")) o.mirror = 1;
        else if (!strcmp(a, "--thin") && more) o.thin = atof(argv[++i]);
        else if (!strcmp(a, "--limit") && more) o.limit = atoi(argv[++i]);
        else if (!strcmp(a, "--fps") && more) o.fps = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "-q")) o.quiet = 1;
        else {
            fprintf(stderr, "tracemove-db build: unknown or incomplete option %s.\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!o.out_path) {
        fprintf(stderr, "tracemove-db build: say where to write the database with -o FILE.\n");
        return 2;
    }
    return build_run(&o);
}

static int db_open_or_say(tm_db_t *db, const char *path)
{
    if (tm_db_open(db, path, NULL) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", tm_db_message(db));
        return -1;
    }
    return 0;
}

/* Folder part of a source string ("tracemove-edges/ml-00_2-001.png"). */
static int source_group_len(const char *s)
{
    const char *slash = strrchr(s, '/');
    return slash ? (int)(slash - s) : 0;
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
    /* sources: runs of images sharing a folder prefix */
    for (uint32_t i = 0; i < n;) {
        tm_db_image_t m;
        tm_db_image_get(&db, i, &m);
        int gl = source_group_len(m.source);
        uint32_t j = i + 1;
        for (; j < n; j++) {
            tm_db_image_t m2;
            tm_db_image_get(&db, j, &m2);
            if (source_group_len(m2.source) != gl || strncmp(m.source, m2.source, (size_t)gl)) break;
        }
        printf("  source %.*s: %u images\n", gl ? gl : 6, gl ? m.source : "(none)", j - i);
        i = j;
    }
    uint32_t cc = tm_db_clip_count(&db);
    printf("clips: %u\n", cc);
    for (uint32_t c = 0; c < cc; c++) {
        tm_db_clip_t cl;
        tm_db_clip_get(&db, c, &cl);
        printf("  %s [%s]: %u frames at %g fps, %u views, %u joints\n", cl.name, cl.label,
               cl.frame_count, cl.fps, cl.view_count, cl.joint_count);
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
    printf("all CRCs ok\n");
    tm_db_close(&db);
    return 0;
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
    if (!strcmp(cmd, "build")) return cmd_build(argc - 2, argv + 2);
    if (!strcmp(cmd, "info") && argc == 3) return cmd_info(argv[2]);
    if (!strcmp(cmd, "verify") && argc == 3) return cmd_verify(argv[2]);
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help")) { usage(stdout); return 0; }
    usage(stderr);
    return 2;
}
