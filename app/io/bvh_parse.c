/* bvh_parse.c — the BVH parser: HIERARCHY (joints, offsets, channels, End
 * Sites) and MOTION (frame count, frame time, one frame of values a line),
 * validated as bvh.h describes; tm_bvh_load reads a file first.
 *
 * Every size is bounded by bvh.h's limits; joint recursion by
 * TM_BVH_MAX_DEPTH, so the C stack stays small.  Offline code: allocates
 * with malloc, tm_bvh_free releases.  Depends on bvh_internal.h, libc. */
#include "bvh_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- hierarchy ---------------------------------------------------------- */

typedef struct {
    tm_bvh_lexer_t lx;
    tm_bvh_t *bvh;
    int cap_joints;
} parser_t;

#define PFAIL(ps, st, line, ...)                                            \
    tm_bvh_fail((ps)->lx.err, (ps)->lx.err_size, (st), (ps)->lx.name, (line),      \
                __VA_ARGS__)

static tm_bvh_status_t expect_token(parser_t *ps, tm_bvh_token_t *t, const char *what)
{
    if (!tm_bvh_next_token(&ps->lx, t))
        return PFAIL(ps, TM_BVH_ERR_TRUNCATED, t->line,
                     "file ends where %s was expected", what);
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_offset(parser_t *ps, float out[3])
{
    for (int i = 0; i < 3; i++) {
        tm_bvh_token_t t;
        char show[32];
        tm_bvh_status_t st = expect_token(ps, &t, "an OFFSET value");
        if (st) return st;
        double v;
        int r = tm_bvh_tok_number(&t, &v);
        if (r == -2 || r == -3)
            return PFAIL(ps, TM_BVH_ERR_VALUE, t.line,
                         r == -2 ? "OFFSET value '%s' is not a finite number"
                                 : "OFFSET value '%s' is out of range (beyond ±1e30)",
                         tm_bvh_tok_show(&t, show, sizeof show));
        if (r)
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "OFFSET needs 3 numbers, found '%s'",
                         tm_bvh_tok_show(&t, show, sizeof show));
        out[i] = (float)v;
    }
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_channels(parser_t *ps, tm_bvh_joint_t *j)
{
    tm_bvh_token_t t;
    char show[32];
    tm_bvh_status_t st = expect_token(ps, &t, "the channel count");
    if (st) return st;
    long n;
    if (tm_bvh_tok_int(&t, &n))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "CHANNELS needs a count, found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if (n < 0 || n > TM_BVH_MAX_JOINT_CHANNELS)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, t.line,
                     "joint '%s' has %ld channels (limit %d)", j->name, n,
                     TM_BVH_MAX_JOINT_CHANNELS);
    static const char *const names[6] = { "Xposition", "Yposition",
                                          "Zposition", "Xrotation",
                                          "Yrotation", "Zrotation" };
    for (long i = 0; i < n; i++) {
        if ((st = expect_token(ps, &t, "a channel name"))) return st;
        int k;
        for (k = 0; k < 6; k++)
            if (tm_bvh_tok_is(&t, names[k])) break;
        if (k == 6)
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "unknown channel '%s' (expected Xposition ... "
                         "Zrotation)", tm_bvh_tok_show(&t, show, sizeof show));
        j->channel[i] = (unsigned char)k;
    }
    j->n_channels = (int)n;
    j->first_channel = ps->bvh->n_channels;
    ps->bvh->n_channels += (int)n;
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_end_site(parser_t *ps, int parent)
{
    tm_bvh_token_t t;
    char show[32];
    tm_bvh_status_t st = expect_token(ps, &t, "'Site'");
    if (st) return st;
    if (!tm_bvh_tok_is(&t, "Site"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected 'End Site', found 'End %s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if ((st = expect_token(ps, &t, "'{'"))) return st;
    if (!tm_bvh_tok_is(&t, "{"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '{' after End Site, found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if ((st = expect_token(ps, &t, "OFFSET"))) return st;
    if (!tm_bvh_tok_is(&t, "OFFSET"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected OFFSET in End Site, found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    float off[3];
    if ((st = parse_offset(ps, off))) return st;
    if ((st = expect_token(ps, &t, "'}'"))) return st;
    if (!tm_bvh_tok_is(&t, "}"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '}' to close End Site, found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    tm_bvh_joint_t *j = &ps->bvh->joints[parent];
    /* A second End Site adds nothing FK needs; the first one is the tip. */
    if (!j->has_end) {
        j->has_end = 1;
        memcpy(j->end_offset, off, sizeof off);
    }
    return TM_BVH_OK;
}

/* Parses "NAME { ... }" after ROOT or JOINT.  Recursion depth is bounded by
 * TM_BVH_MAX_DEPTH, so the C stack stays small. */
static tm_bvh_status_t parse_joint(parser_t *ps, int parent, int depth,
                                   int keyword_line)
{
    tm_bvh_token_t t;
    char show[32];
    tm_bvh_status_t st;
    tm_bvh_t *b = ps->bvh;
    if (depth > TM_BVH_MAX_DEPTH)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, keyword_line,
                     "joints nested deeper than %d", TM_BVH_MAX_DEPTH);
    if (b->n_joints >= TM_BVH_MAX_JOINTS)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, keyword_line,
                     "more than %d joints", TM_BVH_MAX_JOINTS);
    if ((st = expect_token(ps, &t, "a joint name"))) return st;
    if (tm_bvh_tok_is(&t, "{") || tm_bvh_tok_is(&t, "}"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line, "joint has no name");
    if (t.len >= TM_BVH_NAME_MAX)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, t.line,
                     "joint name longer than %d characters",
                     TM_BVH_NAME_MAX - 1);
    if (b->n_joints == ps->cap_joints) {
        int cap = ps->cap_joints ? ps->cap_joints * 2 : 32;
        if (cap > TM_BVH_MAX_JOINTS) cap = TM_BVH_MAX_JOINTS;
        tm_bvh_joint_t *nj = realloc(b->joints, (size_t)cap * sizeof *nj);
        if (!nj) return PFAIL(ps, TM_BVH_ERR_NOMEM, t.line, "out of memory");
        b->joints = nj;
        ps->cap_joints = cap;
    }
    int self = b->n_joints++;
    tm_bvh_joint_t *j = &b->joints[self];
    memset(j, 0, sizeof *j);
    memcpy(j->name, t.s, t.len);
    j->name[t.len] = '\0';
    j->parent = parent;
    j->line = keyword_line;
    j->first_channel = b->n_channels;

    if ((st = expect_token(ps, &t, "'{'"))) return st;
    if (!tm_bvh_tok_is(&t, "{"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '{' after joint '%s', found '%s'",
                     b->joints[self].name, tm_bvh_tok_show(&t, show, sizeof show));
    int have_offset = 0, have_channels = 0, have_children = 0;
    for (;;) {
        if (!tm_bvh_next_token(&ps->lx, &t))
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED, t.line,
                         "file ends inside joint '%s' (missing '}')",
                         b->joints[self].name);
        j = &b->joints[self]; /* the array may have moved */
        if (tm_bvh_tok_is(&t, "}")) break;
        if (tm_bvh_tok_is(&t, "OFFSET")) {
            if (have_offset)
                return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                             "second OFFSET in joint '%s'", j->name);
            have_offset = 1;
            if ((st = parse_offset(ps, j->offset))) return st;
        } else if (tm_bvh_tok_is(&t, "CHANNELS")) {
            if (have_channels)
                return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                             "second CHANNELS in joint '%s'", j->name);
            /* Values are laid out in the order CHANNELS lines appear;
             * after a child that order would be ambiguous. */
            if (have_children)
                return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                             "CHANNELS of joint '%s' after its children",
                             j->name);
            have_channels = 1;
            if ((st = parse_channels(ps, j))) return st;
        } else if (tm_bvh_tok_is(&t, "JOINT")) {
            have_children = 1;
            if ((st = parse_joint(ps, self, depth + 1, t.line))) return st;
        } else if (tm_bvh_tok_is(&t, "End")) {
            have_children = 1;
            if ((st = parse_end_site(ps, self))) return st;
        } else if (tm_bvh_tok_is(&t, "MOTION") || tm_bvh_tok_is(&t, "ROOT")) {
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "'%s' inside joint '%s' (missing '}')",
                         tm_bvh_tok_show(&t, show, sizeof show), j->name);
        } else {
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "unexpected '%s' in joint '%s'",
                         tm_bvh_tok_show(&t, show, sizeof show), j->name);
        }
    }
    if (!have_offset)
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "joint '%s' has no OFFSET", b->joints[self].name);
    return TM_BVH_OK;
}

/* ---- motion ------------------------------------------------------------- */

/* "Frames:" may be one token or "Frames" ":". */
static tm_bvh_status_t expect_label(parser_t *ps, const char *word,
                                    const char *shown)
{
    tm_bvh_token_t t;
    char show[32];
    char with_colon[32];
    snprintf(with_colon, sizeof with_colon, "%s:", word);
    tm_bvh_status_t st = expect_token(ps, &t, shown);
    if (st) return st;
    if (tm_bvh_tok_is(&t, with_colon)) return TM_BVH_OK;
    if (tm_bvh_tok_is(&t, word)) {
        if ((st = expect_token(ps, &t, "':'"))) return st;
        if (tm_bvh_tok_is(&t, ":")) return TM_BVH_OK;
    }
    return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line, "expected '%s', found '%s'",
                 shown, tm_bvh_tok_show(&t, show, sizeof show));
}

/* After the n declared frames: only whole frames (ignored), see bvh.h. */
static tm_bvh_status_t parse_extra_frames(parser_t *ps, long n)
{
    tm_bvh_t *b = ps->bvh;
    tm_bvh_token_t t;
    for (;;) {
        tm_bvh_skip_space(&ps->lx, 0);
        if (ps->lx.p >= ps->lx.end) break;
        int line = ps->lx.line;
        long count = 0;
        int numbers = 1;
        for (;;) {
            tm_bvh_skip_space(&ps->lx, 1);
            if (ps->lx.p >= ps->lx.end || *ps->lx.p == '\n') break;
            tm_bvh_next_token(&ps->lx, &t);
            double v;
            if (tm_bvh_tok_number(&t, &v)) numbers = 0;
            count++;
        }
        if (!numbers || count != b->n_channels)
            return PFAIL(ps, TM_BVH_ERR_COUNT, line,
                         "unexpected data after the %ld frames that "
                         "'Frames:' declares", n);
        if (b->extra_frames < 0x7fffffff) b->extra_frames++;
    }
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_motion(parser_t *ps)
{
    tm_bvh_t *b = ps->bvh;
    tm_bvh_token_t t;
    char show[32];
    tm_bvh_status_t st;
    if ((st = expect_label(ps, "Frames", "Frames:"))) return st;
    if ((st = expect_token(ps, &t, "the frame count"))) return st;
    long n;
    if (tm_bvh_tok_int(&t, &n))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "Frames: needs a whole number, found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if (n < 1)
        return PFAIL(ps, TM_BVH_ERR_COUNT, t.line,
                     "Frames: %ld (need at least 1)", n);
    if (n > TM_BVH_MAX_FRAMES)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, t.line,
                     "Frames: %ld is above the limit of %d", n,
                     TM_BVH_MAX_FRAMES);
    if ((long long)n * b->n_channels > TM_BVH_MAX_VALUES)
        return PFAIL(ps, TM_BVH_ERR_LIMIT, t.line,
                     "%ld frames of %d values is above the limit of %d "
                     "values", n, b->n_channels, TM_BVH_MAX_VALUES);
    if ((st = expect_token(ps, &t, "'Frame Time:'"))) return st;
    if (!tm_bvh_tok_is(&t, "Frame"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected 'Frame Time:', found '%s'",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if ((st = expect_label(ps, "Time", "Frame Time:"))) return st;
    if ((st = expect_token(ps, &t, "the frame time"))) return st;
    double ft;
    if (tm_bvh_tok_number(&t, &ft))
        return PFAIL(ps, TM_BVH_ERR_VALUE, t.line,
                     "Frame Time '%s' is not a finite number",
                     tm_bvh_tok_show(&t, show, sizeof show));
    if (!(ft >= 1e-5 && ft <= 10.0))
        return PFAIL(ps, TM_BVH_ERR_VALUE, t.line,
                     "Frame Time %g s is outside 0.00001-10 s", ft);
    b->frame_time = ft;

    /* Each value takes at least one byte, so the bytes left bound how many
     * frames can really follow: allocate no more than that, whatever the
     * header claims (a 20-byte file saying "Frames: 1000000" must not get
     * hundreds of megabytes). */
    size_t left = (size_t)(ps->lx.end - ps->lx.p);
    size_t cap = (size_t)n;
    size_t fit = left / (size_t)b->n_channels + 1;
    if (cap > fit) cap = fit;
    b->values = malloc(cap * (size_t)b->n_channels * sizeof *b->values);
    if (!b->values)
        return PFAIL(ps, TM_BVH_ERR_NOMEM, t.line, "out of memory for %ld "
                     "frames", n);

    /* The rest of the header line must be empty. */
    tm_bvh_skip_space(&ps->lx, 1);
    if (ps->lx.p < ps->lx.end && *ps->lx.p != '\n') {
        tm_bvh_next_token(&ps->lx, &t);
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "unexpected '%s' after the frame time",
                     tm_bvh_tok_show(&t, show, sizeof show));
    }
    for (long f = 0; f < n; f++) {
        tm_bvh_skip_space(&ps->lx, 0); /* blank lines between frames are fine */
        if (ps->lx.p >= ps->lx.end)
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED,
                         tm_bvh_eof_line(&ps->lx, ps->lx.end - 1),
                         "file ends after %ld of %ld frames", f, n);
        if ((size_t)f >= cap) /* cannot happen: see "fit" above */
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED, ps->lx.line,
                         "file ends after %ld of %ld frames", f, n);
        int line = ps->lx.line;
        float *row = b->values + (size_t)f * (size_t)b->n_channels;
        long count = 0;
        for (;;) {
            tm_bvh_skip_space(&ps->lx, 1);
            if (ps->lx.p >= ps->lx.end || *ps->lx.p == '\n') break;
            tm_bvh_next_token(&ps->lx, &t);
            double v;
            int r = tm_bvh_tok_number(&t, &v);
            if (r == -2 || r == -3)
                return PFAIL(ps, TM_BVH_ERR_VALUE, line,
                             r == -2 ? "frame %ld value %ld '%s' is not a finite number"
                                     : "frame %ld value %ld '%s' is out of range (beyond ±1e30)",
                             f, count + 1, tm_bvh_tok_show(&t, show, sizeof show));
            if (r)
                return PFAIL(ps, TM_BVH_ERR_VALUE, line,
                             "frame %ld value %ld '%s' is not a number", f,
                             count + 1, tm_bvh_tok_show(&t, show, sizeof show));
            if (count < b->n_channels) row[count] = (float)v;
            count++;
        }
        if (count != b->n_channels)
            return PFAIL(ps, TM_BVH_ERR_COUNT, line,
                         "frame %ld has %ld values, expected %d", f, count,
                         b->n_channels);
        b->n_frames = (int)f + 1;
    }
    return parse_extra_frames(ps, n);
}

void tm_bvh_free(tm_bvh_t *bvh)
{
    if (!bvh) return;
    free(bvh->joints);
    free(bvh->values);
    memset(bvh, 0, sizeof *bvh);
}

tm_bvh_status_t tm_bvh_parse(tm_bvh_t *bvh, const char *data, size_t size,
                             const char *name, char *err, size_t err_size)
{
    if (!name) name = "bvh";
    if (!bvh || (!data && size))
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                           "no buffer to parse");
    memset(bvh, 0, sizeof *bvh);
    if (err && err_size) err[0] = '\0';
    tm_bvh_status_t st = tm_bvh_check_lines(data, size, name, err, err_size);
    if (st) return st;

    parser_t ps = { { data, data + size, 1, name, err, err_size }, bvh, 0 };
    tm_bvh_token_t t;
    char show[32];
    if (!tm_bvh_next_token(&ps.lx, &t))
        st = PFAIL(&ps, TM_BVH_ERR_TRUNCATED, t.line, "empty file");
    else if (!tm_bvh_tok_is(&t, "HIERARCHY"))
        st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                   "expected HIERARCHY, found '%s' (not a BVH file?)",
                   tm_bvh_tok_show(&t, show, sizeof show));
    else if (!(st = expect_token(&ps, &t, "ROOT"))) {
        if (!tm_bvh_tok_is(&t, "ROOT"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "expected ROOT, found '%s'",
                       tm_bvh_tok_show(&t, show, sizeof show));
        else
            st = parse_joint(&ps, -1, 1, t.line);
    }
    if (!st && bvh->n_channels == 0)
        st = PFAIL(&ps, TM_BVH_ERR_COUNT, ps.lx.line,
                   "the hierarchy has no CHANNELS, so there is no motion");
    if (!st && !(st = expect_token(&ps, &t, "MOTION"))) {
        if (tm_bvh_tok_is(&t, "ROOT"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "a second ROOT is not supported");
        else if (tm_bvh_tok_is(&t, "}"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "unmatched '}' after the hierarchy");
        else if (!tm_bvh_tok_is(&t, "MOTION"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "expected MOTION, found '%s'",
                       tm_bvh_tok_show(&t, show, sizeof show));
    }
    if (!st) st = parse_motion(&ps);
    if (st) tm_bvh_free(bvh);
    return st;
}

tm_bvh_status_t tm_bvh_load(tm_bvh_t *bvh, const char *path, char *err,
                            size_t err_size)
{
    if (!bvh || !path)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, "bvh", 0,
                           "no file name");
    memset(bvh, 0, sizeof *bvh);
    char *buf;
    size_t size;
    tm_bvh_status_t st = tm_bvh_read_file(path, TM_BVH_MAX_FILE, &buf, &size, err,
                                          err_size);
    if (st) return st;
    st = tm_bvh_parse(bvh, buf, size, path, err, err_size);
    free(buf);
    return st;
}

int tm_bvh_find_joint(const tm_bvh_t *bvh, const char *name)
{
    if (!bvh || !name) return -1;
    for (int i = 0; i < bvh->n_joints; i++)
        if (strcmp(bvh->joints[i].name, name) == 0) return i;
    return -1;
}
