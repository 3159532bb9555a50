/* mocap.c — see mocap.h.  Clip specs, clips files, the motion index,
 * loading and preparing clips (with the lead-in rule for automatic
 * starts).  Builder-only; allocates.  Depends on io/bvh.h,
 * io/motion_prep.h, shadow/hintdb.h (the writer's clip input), libc. */
#include "mocap.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/bvh.h"

/* A time: a decimal number of seconds, "end" (−1) or "auto"
 * (TM_MOCAP_AUTO: the lead-in rule picks it). */
static int time_parse(const char *s, size_t len, float *out)
{
    char buf[64];
    if (len == 0 || len >= sizeof buf) return -1;
    memcpy(buf, s, len);
    buf[len] = 0;
    if (!strcmp(buf, "end") || !strcmp(buf, "-")) { *out = -1.0f; return 0; }
    if (!strcmp(buf, "auto")) { *out = TM_MOCAP_AUTO; return 0; }
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (errno || *end || !isfinite(v) || v < 0 || v > 1e7) return -1;
    *out = (float)v;
    return 0;
}

static void label_default(const char *path, char *label, size_t size)
{
    /* a file named after its motion ("02_01_walk.bvh") labels itself */
    /* backward walking first: it must not pass for a walk (design §4.2) */
    static const char *const known[] = { "walk-back", "walk_back", "backward", "walk", "run", "jump", "hop",
                                         "dash", "jog", "skip", NULL };
    static const char *const label_of[] = { "walk-back", "walk-back", "walk-back", "walk", "run", "jump", "hop",
                                            "dash", "jog", "skip" };
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    for (int i = 0; known[i]; i++)
        if (strstr(base, known[i])) { snprintf(label, size, "%s", label_of[i]); return; }
    snprintf(label, size, "motion");
}

int mocap_spec_parse(const char *arg, tm_mocap_kind_t kind, tm_mocap_spec_t *out,
                     char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    out->kind = kind;
    out->t1 = -1.0f;
    /* fields from the right, so a path may hold ':' */
    const char *c3 = strrchr(arg, ':');
    const char *path_end = arg + strlen(arg);
    const char *label = NULL;
    size_t label_len = 0;
    if (c3) {
        const char *c2 = NULL, *c1 = NULL;
        for (const char *p = c3 - 1; p >= arg; p--)
            if (*p == ':') { c2 = p; break; }
        if (c2)
            for (const char *p = c2 - 1; p >= arg; p--)
                if (*p == ':') { c1 = p; break; }
        float a, b;
        if (c1 && time_parse(c2 + 1, (size_t)(c3 - c2 - 1), &a) == 0 &&
            time_parse(c3 + 1, strlen(c3 + 1), &b) == 0 && b != TM_MOCAP_AUTO) {
            out->auto_start = a == TM_MOCAP_AUTO;
            if (a < 0) a = 0;
            out->t0 = a;
            out->t1 = b;
            label = c1 + 1;
            label_len = (size_t)(c2 - c1 - 1);
            path_end = c1;
        } else if (c1 && (size_t)(c1 - arg) < sizeof out->path && c2 > c1 + 1) {
            /* FILE:LABEL:T0:T1 whose FILE exists, with a time that is not
             * one: say which, rather than look for a file "FILE:LABEL:T0" */
            char path[sizeof out->path];
            memcpy(path, arg, (size_t)(c1 - arg));
            path[c1 - arg] = 0;
            if (access(path, F_OK) == 0) {
                int bad0 = time_parse(c2 + 1, (size_t)(c3 - c2 - 1), &a) != 0;
                snprintf(err, err_size, "the clip \"%.200s\" has the %s time \"%.*s\", which is not seconds "
                         "from 0 to 10000000 (nor %s)", arg, bad0 ? "start" : "end",
                         bad0 ? (int)(c3 - c2 - 1) : (int)strlen(c3 + 1), bad0 ? c2 + 1 : c3 + 1,
                         bad0 ? "auto" : "end");
                return -1;
            }
            label = c3 + 1;
            label_len = strlen(c3 + 1);
            path_end = c3;
        } else {
            label = c3 + 1;
            label_len = strlen(c3 + 1);
            path_end = c3;
        }
    }
    size_t plen = (size_t)(path_end - arg);
    if (plen == 0 || plen >= sizeof out->path) {
        snprintf(err, err_size, "the clip \"%.200s\" has no file name (expected FILE[:LABEL[:T0:T1]])", arg);
        return -1;
    }
    memcpy(out->path, arg, plen);
    out->path[plen] = 0;
    if (label && label_len) {
        if (label_len >= sizeof out->label) {
            snprintf(err, err_size, "the label in \"%.200s\" is longer than %d characters", arg,
                     (int)sizeof out->label - 1);
            return -1;
        }
        memcpy(out->label, label, label_len);
        out->label[label_len] = 0;
    } else {
        label_default(out->path, out->label, sizeof out->label);
    }
    if (out->t1 >= 0 && out->t1 <= out->t0) {
        snprintf(err, err_size, "the clip \"%.200s\" ends before it starts", arg);
        return -1;
    }
    return 0;
}

static int path_is_planar(const char *p)
{
    size_t l = strlen(p);
    return strstr(p, ".3d") && !(l > 4 && !strcmp(p + l - 4, ".bvh"));
}

/* The folder of a list file, with its '/', that relative paths in it are
 * relative to ("" for the current folder). */
static void folder_of(const char *path, char dir[TM_MOCAP_PATH_MAX])
{
    snprintf(dir, TM_MOCAP_PATH_MAX, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) slash[1] = 0; else dir[0] = 0;
}

/* A list file's PATH as a spec path: absolute, or relative to dir. */
static void spec_set_path(tm_mocap_spec_t *s, const char *dir, const char *p)
{
    if (p[0] == '/') snprintf(s->path, sizeof s->path, "%s", p);
    else snprintf(s->path, sizeof s->path, "%.500s%.500s", dir, p);
    s->kind = path_is_planar(p) ? TM_MOCAP_PLANAR : TM_MOCAP_BVH;
}

/* Appends s to the malloc'd array *out of *n specs (capacity *cap). */
static int specs_push(tm_mocap_spec_t **out, int *n, int *cap, const tm_mocap_spec_t *s)
{
    if (*n == *cap) {
        int ncap = *cap ? *cap * 2 : 16;
        tm_mocap_spec_t *ns = realloc(*out, (size_t)ncap * sizeof *ns);
        if (!ns) return -1;
        *out = ns;
        *cap = ncap;
    }
    (*out)[(*n)++] = *s;
    return 0;
}

int mocap_clips_file_read(const char *path, tm_mocap_spec_t **out, int *n,
                          char *err, size_t err_size)
{
    *out = NULL;
    *n = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, err_size, "the clips file %.300s cannot be read (%s)", path, strerror(errno));
        return -1;
    }
    char dir[TM_MOCAP_PATH_MAX];
    folder_of(path, dir);
    char line[4096];
    int lineno = 0, cap = 0, rc = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash) *hash = 0;
        char p[TM_MOCAP_PATH_MAX], label[TM_MOTION_LABEL_MAX + 8], t0s[64], t1s[64], name[TM_MOTION_NAME_MAX + 8];
        name[0] = 0;
        int got = sscanf(line, "%1023s %39s %63s %63s %71s", p, label, t0s, t1s, name);
        if (got <= 0) continue;
        tm_mocap_spec_t s;
        memset(&s, 0, sizeof s);
        int bad = got < 4 || time_parse(t0s, strlen(t0s), &s.t0) || time_parse(t1s, strlen(t1s), &s.t1);
        if (!bad && s.t0 == TM_MOCAP_AUTO) s.auto_start = 1, s.t0 = 0.0f;
        if (bad || s.t1 == TM_MOCAP_AUTO || strlen(label) >= sizeof s.label || strlen(name) >= sizeof s.name ||
            s.t0 < 0 || (s.t1 >= 0 && s.t1 <= s.t0)) {
            snprintf(err, err_size, "%.300s:%d: expected \"PATH LABEL T0 T1 [NAME]\" with T0 < T1 (seconds, "
                     "auto or end)", path, lineno);
            rc = -1;
            break;
        }
        spec_set_path(&s, dir, p);
        snprintf(s.label, sizeof s.label, "%s", label);
        snprintf(s.name, sizeof s.name, "%s", name);
        if (specs_push(out, n, &cap, &s)) {
            snprintf(err, err_size, "out of memory reading %.300s", path);
            rc = -1;
            break;
        }
    }
    fclose(f);
    if (rc == 0 && *n == 0) {
        snprintf(err, err_size, "the clips file %.300s lists no clips", path);
        rc = -1;
    }
    if (rc) { free(*out); *out = NULL; *n = 0; }
    return rc;
}

/* Splits line (no newline) at tabs into at most max fields; returns the
 * count.  The fields point into line, which is modified. */
static int split_tabs(char *line, char **field, int max)
{
    int k = 0;
    for (char *p = line; k < max;) {
        field[k++] = p;
        char *tab = strchr(p, '\t');
        if (!tab) break;
        *tab = 0;
        p = tab + 1;
    }
    return k;
}

/* 1 when s is empty or only white space. */
static int is_blank(const char *s)
{
    for (; *s; s++)
        if (!isspace((unsigned char)*s)) return 0;
    return 1;
}

/* One data line of the index into s; 0 ok, -1 with err (no file:line). */
static int index_line(char *line, int file_col, int label_col, const char *dir, tm_mocap_spec_t *s,
                      char *err, size_t err_size)
{
    char *field[TM_MOCAP_INDEX_MAX_COLUMNS];
    int k = split_tabs(line, field, TM_MOCAP_INDEX_MAX_COLUMNS);
    const char *file = file_col < k ? field[file_col] : "";
    const char *label = label_col < k ? field[label_col] : "";
    memset(s, 0, sizeof *s);
    if (is_blank(file) || is_blank(label) || strpbrk(label, " \r") || strpbrk(file, "\r")) {
        snprintf(err, err_size, "expected a clip's file and its motion label in the \"file\" and \"label\" "
                 "columns, separated by tabs");
        return -1;
    }
    if (strlen(label) >= sizeof s->label) {
        snprintf(err, err_size, "the label \"%.40s\" is longer than %d characters", label,
                 (int)sizeof s->label - 1);
        return -1;
    }
    if (strlen(file) + strlen(dir) >= sizeof s->path) {
        snprintf(err, err_size, "the file name is longer than %d characters", TM_MOCAP_PATH_MAX - 1);
        return -1;
    }
    spec_set_path(s, dir, file);
    snprintf(s->label, sizeof s->label, "%s", label);
    s->auto_start = 1;
    s->t1 = -1.0f;
    return 0;
}

/* The "file" and "label" columns of the header line; 0 ok. */
static int index_header(char *line, int *file_col, int *label_col)
{
    char *field[TM_MOCAP_INDEX_MAX_COLUMNS];
    int k = split_tabs(line, field, TM_MOCAP_INDEX_MAX_COLUMNS);
    *file_col = *label_col = -1;
    for (int i = 0; i < k; i++) {
        if (!strcmp(field[i], "file")) *file_col = i;
        if (!strcmp(field[i], "label")) *label_col = i;
    }
    return *file_col >= 0 && *label_col >= 0 ? 0 : -1;
}

int mocap_index_read(const char *path, tm_mocap_spec_t **out, int *n, char *err, size_t err_size)
{
    *out = NULL;
    *n = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, err_size, "the motion index %.300s cannot be read (%s)", path, strerror(errno));
        return -1;
    }
    char dir[TM_MOCAP_PATH_MAX];
    folder_of(path, dir);
    char line[4096], why[200];
    int lineno = 0, cap = 0, rc = 0, file_col = -1, label_col = -1;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        lineno++;
        size_t len = strlen(line);
        if (len && line[len - 1] == '\n') line[--len] = 0;
        else if (!feof(f)) {
            snprintf(err, err_size, "%.300s:%d: the line is longer than %d characters", path, lineno,
                     (int)sizeof line - 2);
            rc = -1;
            break;
        }
        if (len && line[len - 1] == '\r') line[--len] = 0;
        if (lineno == 1) {
            if (index_header(line, &file_col, &label_col)) {
                snprintf(err, err_size, "%.300s:1: the header does not name a \"file\" and a \"label\" column "
                         "(tab-separated, as in ../shared/data/mocap/index.tsv)", path);
                rc = -1;
            }
            continue;
        }
        if (is_blank(line)) continue;
        tm_mocap_spec_t s;
        if (index_line(line, file_col, label_col, dir, &s, why, sizeof why)) {
            snprintf(err, err_size, "%.300s:%d: %s", path, lineno, why);
            rc = -1;
        } else if (specs_push(out, n, &cap, &s)) {
            snprintf(err, err_size, "out of memory reading %.300s", path);
            rc = -1;
        }
    }
    fclose(f);
    if (rc == 0 && lineno == 0) {
        snprintf(err, err_size, "%.300s:1: the motion index is empty (expected a header line with \"file\" and "
                 "\"label\" columns)", path);
        rc = -1;
    } else if (rc == 0 && *n == 0) {
        snprintf(err, err_size, "the motion index %.300s lists no clips", path);
        rc = -1;
    }
    if (rc) { free(*out); *out = NULL; *n = 0; }
    return rc;
}

static const tm_mocap_motion_t *cache_get(tm_mocap_cache_t *cache, const tm_mocap_spec_t *spec,
                                          char *err, size_t err_size)
{
    for (int i = 0; i < cache->n; i++)
        if (cache->motions[i]->kind == spec->kind && !strcmp(cache->motions[i]->path, spec->path))
            return cache->motions[i];
    tm_mocap_motion_t *m = calloc(1, sizeof *m);
    if (!m) { snprintf(err, err_size, "out of memory loading %.300s", spec->path); return NULL; }
    snprintf(m->path, sizeof m->path, "%s", spec->path);
    m->kind = spec->kind;
    char e[TM_BVH_ERR_MAX];
    tm_bvh_status_t st = spec->kind == TM_MOCAP_PLANAR
        ? tm_tm3d_load(spec->path, TM_TM3D_DEFAULT_FPS, &m->m3, e, sizeof e)
        : tm_bvh_load_motion(spec->path, NULL, &m->m3, e, sizeof e);
    if (st != TM_BVH_OK) {
        snprintf(err, err_size, "%s", e);
        free(m);
        return NULL;
    }
    if (cache->n == cache->cap) {
        int ncap = cache->cap ? cache->cap * 2 : 8;
        tm_mocap_motion_t **nm = realloc(cache->motions, (size_t)ncap * sizeof *nm);
        if (!nm) {
            tm_motion3d_free(&m->m3);
            free(m);
            snprintf(err, err_size, "out of memory loading %.300s", spec->path);
            return NULL;
        }
        cache->motions = nm;
        cache->cap = ncap;
    }
    cache->motions[cache->n++] = m;
    return m;
}

int mocap_clip_load(tm_mocap_cache_t *cache, const tm_mocap_spec_t *spec,
                    const tm_motion_params_t *params, tm_mocap_clip_t *out,
                    char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    const tm_mocap_motion_t *m = cache_get(cache, spec, err, err_size);
    if (!m) return -1;
    out->motion = m;
    tm_mocap_spec_t timed = *spec;
    if (spec->auto_start) {
        timed.t0 = tm_motion_lead_in(&m->m3);
        if (timed.t1 >= 0 && timed.t0 >= timed.t1) timed.t0 = 0.0f;
    }
    spec = &timed;
    const char *base = strrchr(spec->path, '/');
    base = base ? base + 1 : spec->path;
    size_t bl = strcspn(base, ".");
    if (bl == 0) bl = strlen(base);
    snprintf(out->source, sizeof out->source, "%.*s", (int)(bl < 40 ? bl : 40), base);
    char name[TM_MOTION_NAME_MAX];
    if (spec->name[0]) snprintf(name, sizeof name, "%.63s", spec->name);
    else if (spec->t1 >= 0) snprintf(name, sizeof name, "%.34s %.12s %.1f-%.1fs", out->source, spec->label, spec->t0, spec->t1);
    else snprintf(name, sizeof name, "%.34s %.12s %.1fs-end", out->source, spec->label, spec->t0);
    tm_clip_range_t range = { spec->label, name, spec->t0, spec->t1 };
    char e[256];
    tm_motion_status_t st = tm_motion_prepare(&m->m3, &range, params, &out->clip, e, sizeof e);
    if (st != TM_MOTION_OK) {
        snprintf(err, err_size, "%.300s: %s", spec->path, e);
        return -1;
    }
    if (tm_clip2d_mirror(&out->clip, &out->mirror) != TM_MOTION_OK) {
        tm_clip2d_free(&out->clip);
        snprintf(err, err_size, "%.300s: out of memory mirroring the clip", spec->path);
        return -1;
    }
    /* the alignment tm_motion_prepare applies (motion_prep.h), kept for the
     * mannequin's 3D poses */
    out->cphi = 1.0f;
    if (!m->m3.planar) {
        double dur = (m->m3.n_frames - 1) / (double)m->m3.fps;
        double t1 = spec->t1 < 0 || spec->t1 > dur ? dur : spec->t1;
        float phi = -tm_motion_facing_yaw(&m->m3, spec->t0, (float)t1);
        out->cphi = cosf(phi * (float)(M_PI / 180.0));
        out->sphi = sinf(phi * (float)(M_PI / 180.0));
        float pos[TM_JOINT_COUNT * 3];
        tm_motion_sample(&m->m3, spec->t0, pos);
        out->ox = pos[TM_JOINT_ROOT * 3 + 0];
        out->oz = pos[TM_JOINT_ROOT * 3 + 2];
    }
    return 0;
}

void mocap_clip_pose3d(const tm_mocap_clip_t *c, int f, float *out)
{
    tm_motion_sample(&c->motion->m3, c->clip.t0 + f / (double)c->clip.fps, out);
    if (c->motion->m3.planar) return;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        float x = out[j * 3] - c->ox, z = out[j * 3 + 2] - c->oz;
        out[j * 3 + 0] = c->cphi * x + c->sphi * z;
        out[j * 3 + 2] = -c->sphi * x + c->cphi * z;
    }
}

void mocap_clip_db_input(const tm_clip2d_t *k, float bones[TM_JOINT_COUNT],
                         tm_db_clip_in_t *in)
{
    /* bone i of tm_skeleton_bones ends at joint i + 1 */
    bones[0] = 0.0f;
    for (int j = 1; j < TM_JOINT_COUNT; j++) bones[j] = k->bone_len3d[j - 1];
    memset(in, 0, sizeof *in);
    in->name = k->name;
    in->label = k->label;
    in->fps = k->fps;
    in->frame_count = (uint32_t)k->n_frames;
    in->view_count = (uint32_t)k->n_views;
    in->joint_count = TM_JOINT_COUNT;
    in->root_dim = 2u * (uint32_t)k->n_views;
    in->joints = k->joints;
    in->bones = bones;
    in->root = k->root;
    in->view_yaw = k->yaw_deg;
}

void mocap_clip_free(tm_mocap_clip_t *c)
{
    tm_clip2d_free(&c->clip);
    tm_clip2d_free(&c->mirror);
    memset(c, 0, sizeof *c);
}

void mocap_cache_free(tm_mocap_cache_t *cache)
{
    for (int i = 0; i < cache->n; i++) {
        tm_motion3d_free(&cache->motions[i]->m3);
        free(cache->motions[i]);
    }
    free(cache->motions);
    memset(cache, 0, sizeof *cache);
}
