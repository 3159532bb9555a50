/* build.c — see build.h.  `tracemove-db build`. */
#include "build.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hintdb.h"
#include "png_io.h"

#define THUMB 30

typedef struct {
    const tm_build_options_t *opt;
    tm_db_writer_t *w;
    tm_edgemap_work_t ework;
    tm_bice_work_t bwork;
    tm_minhash_t mh;
    tm_edgemap_t em;
    uint8_t grey[TM_EDGE_PIXELS], dark[TM_EDGE_PIXELS];
    tm_db_patch_t patches[TM_BICE_DB_GRID * TM_BICE_DB_GRID];
    float last_thumb[THUMB * THUMB];
    int have_last;
    uint32_t images, thinned, skipped;
    uint64_t patches_total;
} build_t;

/* 30×30 block-mean thumbnail: near-duplicate frames of a sequence differ
 * by little everywhere. */
static void thumb_make(const uint8_t *grey, float *t)
{
    const int b = TM_EDGE_SIZE / THUMB;
    for (int ty = 0; ty < THUMB; ty++)
        for (int tx = 0; tx < THUMB; tx++) {
            int s = 0;
            for (int y = 0; y < b; y++)
                for (int x = 0; x < b; x++) s += grey[(ty * b + y) * TM_EDGE_SIZE + tx * b + x];
            t[ty * THUMB + tx] = (float)s / (b * b);
        }
}

/* Describes one 300×300 grey figure and adds it (and its mirror image). */
static int build_emit_image(build_t *b, const tm_db_image_in_t *meta, const uint8_t *grey)
{
    for (int m = 0; m <= (b->opt->mirror ? 1 : 0); m++) {
        const uint8_t *g = grey;
        tm_db_image_in_t im = *meta;
        if (m) {
            for (int y = 0; y < TM_EDGE_SIZE; y++)
                for (int x = 0; x < TM_EDGE_SIZE; x++)
                    b->grey[y * TM_EDGE_SIZE + x] = grey[y * TM_EDGE_SIZE + TM_EDGE_SIZE - 1 - x];
            g = b->grey;
            im.mirrored = 1;
            /* a known pose mirrors with the image; left/right labels are
             * swapped by the skeleton-aware sources that provide poses */
            if (im.pose_known)
                for (int j = 0; j < TM_DB_POSE_JOINTS; j++)
                    im.pose[j][0] = (float)TM_EDGE_SIZE - im.pose[j][0];
        }
        tm_edgemap_compute(&b->em, g, &b->ework);
        uint32_t np = tm_db_describe_image(&b->em, &b->bwork, &b->mh, b->patches);
        for (int i = 0; i < TM_EDGE_PIXELS; i++) b->dark[i] = (uint8_t)(255 - g[i]);
        if (tm_db_writer_add_image(b->w, &im, b->dark, b->patches, np, NULL) != TM_DB_OK) {
            fprintf(stderr, "tracemove-db: %s\n", tm_db_writer_message(b->w));
            return -1;
        }
        b->images++;
        b->patches_total += np;
    }
    return 0;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static int has_png_suffix(const char *n)
{
    size_t l = strlen(n);
    return l > 4 && (strcmp(n + l - 4, ".png") == 0 || strcmp(n + l - 4, ".PNG") == 0);
}

/* A folder of edge images, in file-name order (reproducible). */
static int source_edges_run(build_t *b, const tm_source_t *src)
{
    DIR *d = opendir(src->path);
    if (!d) {
        fprintf(stderr, "tracemove-db: the edge-image folder %s cannot be read; check the path.\n", src->path);
        return -1;
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!has_png_suffix(e->d_name)) continue;
        if (n == cap) {
            cap = cap ? cap * 2 : 256;
            char **nn = realloc(names, cap * sizeof *nn);
            if (!nn) { closedir(d); return -1; }
            names = nn;
        }
        names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof *names, cmp_str);
    /* the source string keeps the folder's last component and the file */
    const char *base = src->path + strlen(src->path);
    while (base > src->path && base[-1] == '/') base--;
    const char *end = base;
    while (base > src->path && base[-1] != '/') base--;
    int baselen = (int)(end - base);
    int rc = 0, used = 0;
    b->have_last = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        if (b->opt->limit && used >= b->opt->limit) break;
        char path[4096], err[512];
        snprintf(path, sizeof path, "%s/%s", src->path, names[i]);
        uint8_t *img;
        int w, h;
        if (png_io_read_grey(path, &img, &w, &h, err, sizeof err) != 0) {
            fprintf(stderr, "tracemove-db: skipping %s.\n", err);
            b->skipped++;
            continue;
        }
        static uint8_t fitted[TM_EDGE_PIXELS];
        png_io_fit(img, w, h, fitted, TM_EDGE_SIZE);
        free(img);
        if (b->opt->thin > 0) {
            float t[THUMB * THUMB];
            thumb_make(fitted, t);
            double diff = 0;
            for (int k = 0; k < THUMB * THUMB; k++) diff += t[k] > b->last_thumb[k] ? t[k] - b->last_thumb[k] : b->last_thumb[k] - t[k];
            diff /= THUMB * THUMB;
            if (b->have_last && diff < b->opt->thin) { b->thinned++; continue; }
            memcpy(b->last_thumb, t, sizeof t);
            b->have_last = 1;
        }
        char source[600];
        snprintf(source, sizeof source, "%.*s/%s", baselen, base, names[i]);
        tm_db_image_in_t meta;
        memset(&meta, 0, sizeof meta);
        meta.source = source;
        meta.clip = TM_DB_NO_CLIP;
        meta.frame = (uint32_t)i;
        rc = build_emit_image(b, &meta, fitted);
        used++;
    }
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
    return rc;
}

int build_run(const tm_build_options_t *opt)
{
    build_t *b = calloc(1, sizeof *b);
    if (!b) { fprintf(stderr, "tracemove-db: out of memory.\n"); return 1; }
    b->opt = opt;
    tm_edgemap_work_init(&b->ework);
    tm_bice_work_init(&b->bwork);
    tm_minhash_init(&b->mh, TM_MINHASH_SEED);
    clock_t t0 = clock();
    tm_db_writer_params_t p = { opt->fps };
    if (tm_db_writer_open(&b->w, opt->out_path, &p) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", b->w ? tm_db_writer_message(b->w) : "cannot start the writer.");
        if (b->w) tm_db_writer_abort(b->w);
        free(b);
        return 1;
    }
    int rc = 0;
    for (int s = 0; s < opt->source_count && rc == 0; s++) {
        const tm_source_t *src = &opt->sources[s];
        switch (src->kind) {
        case TM_SOURCE_EDGES: rc = source_edges_run(b, src); break;
        }
    }
    if (rc) {
        tm_db_writer_abort(b->w);
        free(b);
        return 1;
    }
    char msg[TM_DB_MESSAGE_MAX];
    if (tm_db_writer_finish(b->w, msg, sizeof msg) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", msg);
        free(b);
        return 1;
    }
    if (!opt->quiet)
        printf("%s: %u images (%u near-duplicates thinned, %u unreadable skipped), %llu patches indexed, %.1f s\n",
               opt->out_path, b->images, b->thinned, b->skipped,
               (unsigned long long)b->patches_total, (double)(clock() - t0) / CLOCKS_PER_SEC);
    free(b);
    return 0;
}
