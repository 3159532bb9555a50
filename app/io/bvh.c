/* bvh.c — BVH and planar ".3d" import, forward kinematics, mapping onto the
 * canonical skeleton, units and up axis.  See bvh.h for the format rules,
 * limits and conventions.
 *
 * The parser is a hand-written tokenizer over a (pointer, end) pair, so it
 * works on bytes that are not NUL-terminated (fuzzing) and never reads past
 * the end.  Every failure goes through fail(), which writes one line
 * "name:line: message".  Depends on skeleton.h, motion.h, libc, libm. */
#include "bvh.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *const status_text[] = {
#define TM_X(id, text) text,
    TM_BVH_STATUS_LIST(TM_X)
#undef TM_X
};

const char *tm_bvh_status_text(tm_bvh_status_t status)
{
    if ((unsigned)status >= sizeof status_text / sizeof status_text[0])
        return "unknown status";
    return status_text[status];
}

/* ---- errors --------------------------------------------------------------- */

static tm_bvh_status_t fail(char *err, size_t err_size, tm_bvh_status_t st,
                            const char *name, int line, const char *fmt, ...)
{
    if (err && err_size) {
        int n = line > 0 ? snprintf(err, err_size, "%s:%d: ", name, line)
                         : snprintf(err, err_size, "%s: ", name);
        if (n < 0) n = 0;
        if ((size_t)n < err_size) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(err + n, err_size - (size_t)n, fmt, ap);
            va_end(ap);
        }
        /* Keep the message on one line whatever the file contained. */
        for (char *c = err; *c; c++)
            if (*c == '\n' || *c == '\r') *c = ' ';
    }
    return st;
}

/* ---- tokenizer -------------------------------------------------------------- */

typedef struct {
    const char *p, *end;
    int line;
    const char *name;
    char *err;
    size_t err_size;
} lexer_t;

typedef struct {
    const char *s;
    size_t len;
    int line;
} token_t;

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' ||
           c == '\v';
}

/* Before any parsing: refuse NUL bytes (binary data) and over-long lines,
 * so later code can assume both away. */
static tm_bvh_status_t check_lines(const char *data, size_t size,
                                   const char *name, char *err,
                                   size_t err_size)
{
    int line = 1;
    size_t start = 0;
    for (size_t i = 0; i < size; i++) {
        if (data[i] == '\0')
            return fail(err, err_size, TM_BVH_ERR_SYNTAX, name, line,
                        "binary data (NUL byte) in a text file");
        if (data[i] == '\n') {
            line++;
            start = i + 1;
        } else if (i - start >= TM_BVH_MAX_LINE) {
            return fail(err, err_size, TM_BVH_ERR_LIMIT, name, line,
                        "line longer than %d bytes", TM_BVH_MAX_LINE);
        }
        if (line >= 0x7fffffff - 1)
            return fail(err, err_size, TM_BVH_ERR_LIMIT, name, line,
                        "too many lines");
    }
    return TM_BVH_OK;
}

/* Skips white space (counting lines); stops at a newline if stop_at_eol. */
static void skip_space(lexer_t *lx, int stop_at_eol)
{
    while (lx->p < lx->end && is_space(*lx->p)) {
        if (*lx->p == '\n') {
            if (stop_at_eol) return;
            lx->line++;
        }
        lx->p++;
    }
}

/* The line to name when the data ends: the last line, not the empty one
 * after a final newline. */
static int eof_line(const lexer_t *lx, const char *start)
{
    if (lx->line > 1 && lx->end > start && lx->end[-1] == '\n')
        return lx->line - 1;
    return lx->line;
}

/* Next token; braces are tokens of their own.  Returns 0 at end of data. */
static int next_token(lexer_t *lx, token_t *t)
{
    skip_space(lx, 0);
    if (lx->p >= lx->end) {
        t->s = lx->end;
        t->len = 0;
        t->line = eof_line(lx, lx->end - 1);
        return 0;
    }
    t->s = lx->p;
    t->line = lx->line;
    if (*lx->p == '{' || *lx->p == '}') {
        lx->p++;
    } else {
        while (lx->p < lx->end && !is_space(*lx->p) && *lx->p != '{' &&
               *lx->p != '}')
            lx->p++;
    }
    t->len = (size_t)(lx->p - t->s);
    return 1;
}

static int tok_is(const token_t *t, const char *word)
{
    size_t n = strlen(word);
    if (t->len != n) return 0;
    for (size_t i = 0; i < n; i++)
        if (tolower((unsigned char)t->s[i]) != tolower((unsigned char)word[i]))
            return 0;
    return 1;
}

/* Copies a token for messages, shortened and with unprintables replaced. */
static const char *tok_show(const token_t *t, char *buf, size_t size)
{
    size_t n = t->len < size - 1 ? t->len : size - 1;
    if (n > 24) n = 24;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t->s[i];
        buf[i] = (c >= 32 && c < 127) ? (char)c : '?';
    }
    buf[n] = '\0';
    if (t->len == 0) snprintf(buf, size, "end of file");
    return buf;
}

/* Parses a finite decimal number.  0 on success. */
static int tok_number(const token_t *t, double *out)
{
    char buf[64];
    if (t->len == 0 || t->len >= sizeof buf) return -1;
    memcpy(buf, t->s, t->len);
    buf[t->len] = '\0';
    char *endp = NULL;
    errno = 0;
    double v = strtod(buf, &endp);
    if (endp != buf + t->len) return -1;
    if (!isfinite(v)) return -2;
    /* Values beyond float range would become inf after conversion. */
    if (fabs(v) > 1e30) return -2;
    *out = v;
    return 0;
}

static int tok_int(const token_t *t, long *out)
{
    char buf[32];
    if (t->len == 0 || t->len >= sizeof buf) return -1;
    memcpy(buf, t->s, t->len);
    buf[t->len] = '\0';
    char *endp = NULL;
    errno = 0;
    long v = strtol(buf, &endp, 10);
    if (endp != buf + t->len || errno == ERANGE) return -1;
    *out = v;
    return 0;
}

/* ---- hierarchy ---------------------------------------------------------- */

typedef struct {
    lexer_t lx;
    tm_bvh_t *bvh;
    int cap_joints;
} parser_t;

#define PFAIL(ps, st, line, ...)                                            \
    fail((ps)->lx.err, (ps)->lx.err_size, (st), (ps)->lx.name, (line),      \
         __VA_ARGS__)

static tm_bvh_status_t expect_token(parser_t *ps, token_t *t, const char *what)
{
    if (!next_token(&ps->lx, t))
        return PFAIL(ps, TM_BVH_ERR_TRUNCATED, t->line,
                     "file ends where %s was expected", what);
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_offset(parser_t *ps, float out[3])
{
    for (int i = 0; i < 3; i++) {
        token_t t;
        char show[32];
        tm_bvh_status_t st = expect_token(ps, &t, "an OFFSET value");
        if (st) return st;
        double v;
        int r = tok_number(&t, &v);
        if (r == -2)
            return PFAIL(ps, TM_BVH_ERR_VALUE, t.line,
                         "OFFSET value '%s' is not a finite number",
                         tok_show(&t, show, sizeof show));
        if (r)
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "OFFSET needs 3 numbers, found '%s'",
                         tok_show(&t, show, sizeof show));
        out[i] = (float)v;
    }
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_channels(parser_t *ps, tm_bvh_joint_t *j)
{
    token_t t;
    char show[32];
    tm_bvh_status_t st = expect_token(ps, &t, "the channel count");
    if (st) return st;
    long n;
    if (tok_int(&t, &n))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "CHANNELS needs a count, found '%s'",
                     tok_show(&t, show, sizeof show));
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
            if (tok_is(&t, names[k])) break;
        if (k == 6)
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "unknown channel '%s' (expected Xposition ... "
                         "Zrotation)", tok_show(&t, show, sizeof show));
        j->channel[i] = (unsigned char)k;
    }
    j->n_channels = (int)n;
    j->first_channel = ps->bvh->n_channels;
    ps->bvh->n_channels += (int)n;
    return TM_BVH_OK;
}

static tm_bvh_status_t parse_end_site(parser_t *ps, int parent)
{
    token_t t;
    char show[32];
    tm_bvh_status_t st = expect_token(ps, &t, "'Site'");
    if (st) return st;
    if (!tok_is(&t, "Site"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected 'End Site', found 'End %s'",
                     tok_show(&t, show, sizeof show));
    if ((st = expect_token(ps, &t, "'{'"))) return st;
    if (!tok_is(&t, "{"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '{' after End Site, found '%s'",
                     tok_show(&t, show, sizeof show));
    if ((st = expect_token(ps, &t, "OFFSET"))) return st;
    if (!tok_is(&t, "OFFSET"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected OFFSET in End Site, found '%s'",
                     tok_show(&t, show, sizeof show));
    float off[3];
    if ((st = parse_offset(ps, off))) return st;
    if ((st = expect_token(ps, &t, "'}'"))) return st;
    if (!tok_is(&t, "}"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '}' to close End Site, found '%s'",
                     tok_show(&t, show, sizeof show));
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
    token_t t;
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
    if (tok_is(&t, "{") || tok_is(&t, "}"))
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
    if (!tok_is(&t, "{"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected '{' after joint '%s', found '%s'",
                     b->joints[self].name, tok_show(&t, show, sizeof show));
    int have_offset = 0, have_channels = 0, have_children = 0;
    for (;;) {
        if (!next_token(&ps->lx, &t))
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED, t.line,
                         "file ends inside joint '%s' (missing '}')",
                         b->joints[self].name);
        j = &b->joints[self]; /* the array may have moved */
        if (tok_is(&t, "}")) break;
        if (tok_is(&t, "OFFSET")) {
            if (have_offset)
                return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                             "second OFFSET in joint '%s'", j->name);
            have_offset = 1;
            if ((st = parse_offset(ps, j->offset))) return st;
        } else if (tok_is(&t, "CHANNELS")) {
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
        } else if (tok_is(&t, "JOINT")) {
            have_children = 1;
            if ((st = parse_joint(ps, self, depth + 1, t.line))) return st;
        } else if (tok_is(&t, "End")) {
            have_children = 1;
            if ((st = parse_end_site(ps, self))) return st;
        } else if (tok_is(&t, "MOTION") || tok_is(&t, "ROOT")) {
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "'%s' inside joint '%s' (missing '}')",
                         tok_show(&t, show, sizeof show), j->name);
        } else {
            return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                         "unexpected '%s' in joint '%s'",
                         tok_show(&t, show, sizeof show), j->name);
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
    token_t t;
    char show[32];
    char with_colon[32];
    snprintf(with_colon, sizeof with_colon, "%s:", word);
    tm_bvh_status_t st = expect_token(ps, &t, shown);
    if (st) return st;
    if (tok_is(&t, with_colon)) return TM_BVH_OK;
    if (tok_is(&t, word)) {
        if ((st = expect_token(ps, &t, "':'"))) return st;
        if (tok_is(&t, ":")) return TM_BVH_OK;
    }
    return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line, "expected '%s', found '%s'",
                 shown, tok_show(&t, show, sizeof show));
}

static tm_bvh_status_t parse_motion(parser_t *ps)
{
    tm_bvh_t *b = ps->bvh;
    token_t t;
    char show[32];
    tm_bvh_status_t st;
    if ((st = expect_label(ps, "Frames", "Frames:"))) return st;
    if ((st = expect_token(ps, &t, "the frame count"))) return st;
    long n;
    if (tok_int(&t, &n))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "Frames: needs a whole number, found '%s'",
                     tok_show(&t, show, sizeof show));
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
    if (!tok_is(&t, "Frame"))
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "expected 'Frame Time:', found '%s'",
                     tok_show(&t, show, sizeof show));
    if ((st = expect_label(ps, "Time", "Frame Time:"))) return st;
    if ((st = expect_token(ps, &t, "the frame time"))) return st;
    double ft;
    if (tok_number(&t, &ft))
        return PFAIL(ps, TM_BVH_ERR_VALUE, t.line,
                     "Frame Time '%s' is not a finite number",
                     tok_show(&t, show, sizeof show));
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
    skip_space(&ps->lx, 1);
    if (ps->lx.p < ps->lx.end && *ps->lx.p != '\n') {
        next_token(&ps->lx, &t);
        return PFAIL(ps, TM_BVH_ERR_SYNTAX, t.line,
                     "unexpected '%s' after the frame time",
                     tok_show(&t, show, sizeof show));
    }
    for (long f = 0; f < n; f++) {
        skip_space(&ps->lx, 0); /* blank lines between frames are fine */
        if (ps->lx.p >= ps->lx.end)
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED,
                         eof_line(&ps->lx, ps->lx.end - 1),
                         "file ends after %ld of %ld frames", f, n);
        if ((size_t)f >= cap) /* cannot happen: see "fit" above */
            return PFAIL(ps, TM_BVH_ERR_TRUNCATED, ps->lx.line,
                         "file ends after %ld of %ld frames", f, n);
        int line = ps->lx.line;
        float *row = b->values + (size_t)f * (size_t)b->n_channels;
        long count = 0;
        for (;;) {
            skip_space(&ps->lx, 1);
            if (ps->lx.p >= ps->lx.end || *ps->lx.p == '\n') break;
            next_token(&ps->lx, &t);
            double v;
            int r = tok_number(&t, &v);
            if (r == -2)
                return PFAIL(ps, TM_BVH_ERR_VALUE, line,
                             "frame %ld value %ld '%s' is not a finite "
                             "number", f, count + 1,
                             tok_show(&t, show, sizeof show));
            if (r)
                return PFAIL(ps, TM_BVH_ERR_VALUE, line,
                             "frame %ld value %ld '%s' is not a number", f,
                             count + 1, tok_show(&t, show, sizeof show));
            if (count < b->n_channels) row[count] = (float)v;
            count++;
        }
        if (count != b->n_channels)
            return PFAIL(ps, TM_BVH_ERR_COUNT, line,
                         "frame %ld has %ld values, expected %d", f, count,
                         b->n_channels);
        b->n_frames = (int)f + 1;
    }
    /* After the declared frames: only whole frames (ignored), see bvh.h. */
    for (;;) {
        skip_space(&ps->lx, 0);
        if (ps->lx.p >= ps->lx.end) break;
        int line = ps->lx.line;
        long count = 0;
        int numbers = 1;
        for (;;) {
            skip_space(&ps->lx, 1);
            if (ps->lx.p >= ps->lx.end || *ps->lx.p == '\n') break;
            next_token(&ps->lx, &t);
            double v;
            if (tok_number(&t, &v)) numbers = 0;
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
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                    "no buffer to parse");
    memset(bvh, 0, sizeof *bvh);
    if (err && err_size) err[0] = '\0';
    tm_bvh_status_t st = check_lines(data, size, name, err, err_size);
    if (st) return st;

    parser_t ps = { { data, data + size, 1, name, err, err_size }, bvh, 0 };
    token_t t;
    char show[32];
    if (!next_token(&ps.lx, &t))
        st = PFAIL(&ps, TM_BVH_ERR_TRUNCATED, t.line, "empty file");
    else if (!tok_is(&t, "HIERARCHY"))
        st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                   "expected HIERARCHY, found '%s' (not a BVH file?)",
                   tok_show(&t, show, sizeof show));
    else if (!(st = expect_token(&ps, &t, "ROOT"))) {
        if (!tok_is(&t, "ROOT"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "expected ROOT, found '%s'",
                       tok_show(&t, show, sizeof show));
        else
            st = parse_joint(&ps, -1, 1, t.line);
    }
    if (!st && bvh->n_channels == 0)
        st = PFAIL(&ps, TM_BVH_ERR_COUNT, ps.lx.line,
                   "the hierarchy has no CHANNELS, so there is no motion");
    if (!st && !(st = expect_token(&ps, &t, "MOTION"))) {
        if (tok_is(&t, "ROOT"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "a second ROOT is not supported");
        else if (tok_is(&t, "}"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "unmatched '}' after the hierarchy");
        else if (!tok_is(&t, "MOTION"))
            st = PFAIL(&ps, TM_BVH_ERR_SYNTAX, t.line,
                       "expected MOTION, found '%s'",
                       tok_show(&t, show, sizeof show));
    }
    if (!st) st = parse_motion(&ps);
    if (st) tm_bvh_free(bvh);
    return st;
}

/* Reads a whole file into a malloc'd buffer, bounded by max bytes. */
static tm_bvh_status_t read_file(const char *path, size_t max, char **out,
                                 size_t *out_size, char *err, size_t err_size)
{
    *out = NULL;
    *out_size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return fail(err, err_size, TM_BVH_ERR_IO, path, 0,
                    "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return fail(err, err_size, TM_BVH_ERR_NOMEM, path, 0, "out of memory");
    }
    for (;;) {
        if (n == cap) {
            if (cap >= max) {
                free(buf);
                fclose(f);
                return fail(err, err_size, TM_BVH_ERR_LIMIT, path, 0,
                            "file larger than %zu bytes", max);
            }
            size_t ncap = cap * 2 > max ? max : cap * 2;
            char *nb = realloc(buf, ncap);
            if (!nb) {
                free(buf);
                fclose(f);
                return fail(err, err_size, TM_BVH_ERR_NOMEM, path, 0,
                            "out of memory");
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return fail(err, err_size, TM_BVH_ERR_IO, path, 0, "read error");
    }
    *out = buf;
    *out_size = n;
    return TM_BVH_OK;
}

tm_bvh_status_t tm_bvh_load(tm_bvh_t *bvh, const char *path, char *err,
                            size_t err_size)
{
    if (!bvh || !path)
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, "bvh", 0,
                    "no file name");
    memset(bvh, 0, sizeof *bvh);
    char *buf;
    size_t size;
    tm_bvh_status_t st = read_file(path, TM_BVH_MAX_FILE, &buf, &size, err,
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

/* ---- forward kinematics -------------------------------------------------- */

typedef struct {
    double r[3][3];
    double t[3];
} xform_t;

/* a = a · R_axis(deg) */
static void rotate_by(double a[3][3], int axis, double deg)
{
    double th = deg * (M_PI / 180.0), c = cos(th), s = sin(th);
    double m[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    switch (axis) {
    case 0: m[1][1] = c; m[1][2] = -s; m[2][1] = s; m[2][2] = c; break;
    case 1: m[0][0] = c; m[0][2] = s; m[2][0] = -s; m[2][2] = c; break;
    default: m[0][0] = c; m[0][1] = -s; m[1][0] = s; m[1][1] = c; break;
    }
    double out[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[i][j] = a[i][0] * m[0][j] + a[i][1] * m[1][j] +
                        a[i][2] * m[2][j];
    memcpy(a, out, sizeof out);
}

static void xform_point(const xform_t *x, const float p[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = x->r[i][0] * p[0] + x->r[i][1] * p[1] + x->r[i][2] * p[2] +
                 x->t[i];
}

void tm_bvh_pose(const tm_bvh_t *bvh, int frame, float *pos, float *end_pos)
{
    if (!bvh || bvh->n_joints <= 0 || !bvh->joints) return;
    if (frame >= bvh->n_frames) frame = bvh->n_frames - 1;
    if (frame < 0) frame = 0;
    const float *row = bvh->values && bvh->n_frames > 0
                           ? bvh->values + (size_t)frame * bvh->n_channels
                           : NULL;
    /* TM_BVH_MAX_JOINTS transforms = 48 KiB: too big for a small stack,
     * fine for this offline code on the heap. */
    xform_t *world = malloc((size_t)bvh->n_joints * sizeof *world);
    if (!world) return;
    for (int i = 0; i < bvh->n_joints; i++) {
        const tm_bvh_joint_t *j = &bvh->joints[i];
        float t[3] = { j->offset[0], j->offset[1], j->offset[2] };
        double r[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
        for (int c = 0; c < j->n_channels; c++) {
            double v = row ? row[j->first_channel + c] : 0.0;
            int ch = j->channel[c];
            if (ch <= TM_BVH_ZPOS) {
                if (row) t[ch] = (float)v; /* replaces the offset: bvh.h */
            } else {
                rotate_by(r, ch - TM_BVH_XROT, v);
            }
        }
        xform_t *w = &world[i];
        if (j->parent < 0 || j->parent >= i) {
            memcpy(w->r, r, sizeof r);
            for (int k = 0; k < 3; k++) w->t[k] = t[k];
        } else {
            const xform_t *p = &world[j->parent];
            xform_point(p, t, w->t);
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++)
                    w->r[a][b] = p->r[a][0] * r[0][b] + p->r[a][1] * r[1][b] +
                                 p->r[a][2] * r[2][b];
        }
        if (pos)
            for (int k = 0; k < 3; k++) pos[i * 3 + k] = (float)w->t[k];
        if (end_pos) {
            double e[3];
            if (j->has_end) xform_point(w, j->end_offset, e);
            else memcpy(e, w->t, sizeof e);
            for (int k = 0; k < 3; k++) end_pos[i * 3 + k] = (float)e[k];
        }
    }
    free(world);
}

/* ---- mapping onto the canonical skeleton ---------------------------------- */

/* Lower case, without a "namespace:" prefix and without '_', '-', '.', ' ',
 * so "mixamorig:LeftArm", "UpperArm_L" and "CC_Base_L_Upperarm" compare as
 * "leftarm", "upperarml", "ccbaselupperarm". */
static void name_normalise(const char *in, char *out, size_t size)
{
    const char *colon = strrchr(in, ':');
    if (colon && colon[1]) in = colon + 1;
    size_t n = 0;
    for (; *in && n + 1 < size; in++) {
        unsigned char c = (unsigned char)*in;
        if (isalnum(c)) out[n++] = (char)tolower(c);
    }
    out[n] = '\0';
}

/* Aliases per limb joint, most specific first.  Order resolves the one real
 * clash: in CMU MotionBuilder files "LeftShoulder" is the collar bone and
 * "LeftArm" the shoulder joint; in 3dsMax files "LeftCollar" is the collar
 * and "LeftShoulder" the shoulder.  "leftarm" is tried first, so a file
 * with both names is read the MotionBuilder way and "leftshoulder" is used
 * only where no "LeftArm" exists; the chain check (each limb joint must
 * descend from the previous one) rejects any other mix-up. */
static const char *const alias_l_shoulder[] = {
    "leftarm", "leftupperarm", "upperarml", "lupperarm", "ccbaselupperarm",
    "lshldr", "leftshoulder", NULL };
static const char *const alias_l_elbow[] = {
    "leftforearm", "leftelbow", "leftlowerarm", "lowerarml", "lforearm",
    "ccbaselforearm", "lelbow", NULL };
static const char *const alias_l_wrist[] = {
    "lefthand", "leftwrist", "handl", "ccbaselhand", "lhand", "lwrist", NULL };
static const char *const alias_l_hip[] = {
    "leftupleg", "leftthigh", "leftupperleg", "upperlegl", "lthigh",
    "ccbaselthigh", "lefthip", "lhip", NULL };
static const char *const alias_l_knee[] = {
    "leftleg", "leftknee", "leftlowerleg", "leftshin", "lowerlegl", "lshin",
    "ccbaselcalf", "lcalf", "lknee", NULL };
static const char *const alias_l_ankle[] = {
    "leftfoot", "leftankle", "footl", "lfoot", "ccbaselfoot", "lankle", NULL };
static const char *const alias_r_shoulder[] = {
    "rightarm", "rightupperarm", "upperarmr", "rupperarm", "ccbaserupperarm",
    "rshldr", "rightshoulder", NULL };
static const char *const alias_r_elbow[] = {
    "rightforearm", "rightelbow", "rightlowerarm", "lowerarmr", "rforearm",
    "ccbaserforearm", "relbow", NULL };
static const char *const alias_r_wrist[] = {
    "righthand", "rightwrist", "handr", "ccbaserhand", "rhand", "rwrist",
    NULL };
static const char *const alias_r_hip[] = {
    "rightupleg", "rightthigh", "rightupperleg", "upperlegr", "rthigh",
    "ccbaserthigh", "righthip", "rhip", NULL };
static const char *const alias_r_knee[] = {
    "rightleg", "rightknee", "rightlowerleg", "rightshin", "lowerlegr",
    "rshin", "ccbasercalf", "rcalf", "rknee", NULL };
static const char *const alias_r_ankle[] = {
    "rightfoot", "rightankle", "footr", "rfoot", "ccbaserfoot", "rankle",
    NULL };
static const char *const alias_head[] = { "head", "ccbasehead", NULL };

static int is_ancestor(const tm_bvh_t *b, int anc, int j)
{
    for (int k = 0; j >= 0 && k <= TM_BVH_MAX_JOINTS; k++) {
        j = b->joints[j].parent;
        if (j == anc) return 1;
    }
    return 0;
}

static int find_alias(const tm_bvh_t *b, const char *const *aliases,
                      const char (*norm)[TM_BVH_NAME_MAX], int must_descend)
{
    for (int a = 0; aliases[a]; a++)
        for (int i = 0; i < b->n_joints; i++)
            if (strcmp(norm[i], aliases[a]) == 0 &&
                (must_descend < 0 || is_ancestor(b, must_descend, i)))
                return i;
    return -1;
}

/* A three-joint limb chain: the first alias of the upper joint for which a
 * middle and lower joint exist below it. */
static void find_limb(const tm_bvh_t *b, const char (*norm)[TM_BVH_NAME_MAX],
                      const char *const *up, const char *const *mid,
                      const char *const *low, int out[3])
{
    out[0] = out[1] = out[2] = -1;
    int first_up = -1;
    for (int a = 0; up[a]; a++)
        for (int i = 0; i < b->n_joints; i++) {
            if (strcmp(norm[i], up[a]) != 0) continue;
            if (first_up < 0) first_up = i;
            int m = find_alias(b, mid, norm, i);
            int l = m >= 0 ? find_alias(b, low, norm, m) : -1;
            if (m >= 0 && l >= 0) {
                out[0] = i, out[1] = m, out[2] = l;
                return;
            }
        }
    /* Report what exists, so the message names only the missing joints. */
    out[0] = first_up;
    out[1] = find_alias(b, mid, norm, first_up >= 0 ? first_up : -1);
    out[2] = find_alias(b, low, norm, out[1] >= 0 ? out[1] : -1);
}

static int common_ancestor(const tm_bvh_t *b, int x, int y)
{
    if (x < 0) return y;
    if (y < 0) return x;
    for (int a = x; a >= 0; a = b->joints[a].parent)
        if (a == y || is_ancestor(b, a, y)) return a;
    return -1;
}

tm_bvh_status_t tm_bvh_map(const tm_bvh_t *bvh, tm_bvh_map_t *map,
                           const char *name, char *err, size_t err_size)
{
    if (!name) name = "bvh";
    if (!bvh || !map || bvh->n_joints <= 0)
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                    "no skeleton to map");
    char (*norm)[TM_BVH_NAME_MAX] = malloc((size_t)bvh->n_joints *
                                           sizeof *norm);
    if (!norm)
        return fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");
    for (int i = 0; i < bvh->n_joints; i++)
        name_normalise(bvh->joints[i].name, norm[i], TM_BVH_NAME_MAX);

    int *m = map->joint;
    for (int j = 0; j < TM_JOINT_COUNT; j++) m[j] = -1;
    int limb[3];
    find_limb(bvh, norm, alias_l_shoulder, alias_l_elbow, alias_l_wrist, limb);
    m[TM_JOINT_L_SHOULDER] = limb[0], m[TM_JOINT_L_ELBOW] = limb[1],
    m[TM_JOINT_L_WRIST] = limb[2];
    find_limb(bvh, norm, alias_r_shoulder, alias_r_elbow, alias_r_wrist, limb);
    m[TM_JOINT_R_SHOULDER] = limb[0], m[TM_JOINT_R_ELBOW] = limb[1],
    m[TM_JOINT_R_WRIST] = limb[2];
    find_limb(bvh, norm, alias_l_hip, alias_l_knee, alias_l_ankle, limb);
    m[TM_JOINT_L_HIP] = limb[0], m[TM_JOINT_L_KNEE] = limb[1],
    m[TM_JOINT_L_ANKLE] = limb[2];
    find_limb(bvh, norm, alias_r_hip, alias_r_knee, alias_r_ankle, limb);
    m[TM_JOINT_R_HIP] = limb[0], m[TM_JOINT_R_KNEE] = limb[1],
    m[TM_JOINT_R_ANKLE] = limb[2];
    m[TM_JOINT_HEAD] = find_alias(bvh, alias_head, norm, -1);
    free(norm);

    /* The trunk is named in too many ways (Spine1, Chest2, abdomen, Waist,
     * Spine02 ...) to list, but its structure is the same everywhere:
     * the chest is where the two arms branch, the pelvis where the legs and
     * the spine branch, the neck the first joint above the chest on the way
     * to the head. */
    int ls = m[TM_JOINT_L_SHOULDER], rs = m[TM_JOINT_R_SHOULDER];
    int lh = m[TM_JOINT_L_HIP], rh = m[TM_JOINT_R_HIP], hd = m[TM_JOINT_HEAD];
    if (ls >= 0 && rs >= 0) {
        int chest = common_ancestor(bvh, ls, rs);
        if (chest >= 0 && hd >= 0 && (chest == hd || !is_ancestor(bvh, chest, hd)))
            chest = -1; /* arms must branch below the head */
        m[TM_JOINT_SPINE] = chest;
    }
    if (m[TM_JOINT_SPINE] >= 0 && lh >= 0 && rh >= 0) {
        int pelvis = common_ancestor(bvh, common_ancestor(bvh, lh, rh),
                                     m[TM_JOINT_SPINE]);
        if (pelvis == m[TM_JOINT_SPINE]) pelvis = -1; /* legs from chest? */
        m[TM_JOINT_ROOT] = pelvis;
    }
    if (m[TM_JOINT_SPINE] >= 0 && hd >= 0) {
        int k = hd;
        while (k >= 0 && bvh->joints[k].parent != m[TM_JOINT_SPINE])
            k = bvh->joints[k].parent;
        m[TM_JOINT_NECK] = (k >= 0 && k != hd) ? k : -1;
    }

    char missing[200];
    size_t n = 0;
    missing[0] = '\0';
    int n_missing = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (m[j] >= 0) continue;
        int w = snprintf(missing + n, sizeof missing - n, "%s%s",
                         n_missing ? ", " : "",
                         tm_skeleton_joint_name((tm_joint_t)j));
        if (w > 0 && (size_t)w < sizeof missing - n) n += (size_t)w;
        n_missing++;
    }
    if (n_missing)
        return fail(err, err_size, TM_BVH_ERR_MAPPING, name, 0,
                    "cannot map to the canonical skeleton: no joint found "
                    "for %s (see bvh.c for the names understood)", missing);
    return TM_BVH_OK;
}

/* ---- units and up axis --------------------------------------------------- */

/* Canonical joints of one frame in file units. */
static void pose_canonical(const tm_bvh_t *b, const tm_bvh_map_t *map,
                           const float *pos, const float *end, float *out)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        int k = map->joint[j];
        for (int c = 0; c < 3; c++) out[j * 3 + c] = pos[k * 3 + c];
    }
    int h = map->joint[TM_JOINT_HEAD];
    if (b->joints[h].has_end)
        for (int c = 0; c < 3; c++)
            out[TM_JOINT_HEAD * 3 + c] = 0.5f * (pos[h * 3 + c] + end[h * 3 + c]);
}

static float detect_unit(float raw_height)
{
    /* metres per unit, in order of preference when two fit equally */
    static const float units[] = { 1.0f, 0.01f, 0.0254f / 0.45f, 0.0254f,
                                   0.001f };
    float best = 0.0f, best_err = 1e30f;
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        float h = raw_height * units[i];
        if (h < 1.0f || h > 2.4f) continue;
        float e = fabsf(logf(h / 1.7f));
        if (e < best_err) best_err = e, best = units[i];
    }
    return best;
}

/* Turns the motion so the body's up direction is +Y. */
static void fix_up_axis(tm_motion3d_t *m)
{
    double up[3] = { 0, 0, 0 };
    int step = m->n_frames > 64 ? m->n_frames / 64 : 1;
    for (int f = 0; f < m->n_frames; f += step) {
        const float *p = m->pos + (size_t)f * TM_JOINT_COUNT * 3;
        for (int c = 0; c < 3; c++)
            up[c] += p[TM_JOINT_HEAD * 3 + c] -
                     0.5 * (p[TM_JOINT_L_ANKLE * 3 + c] +
                            p[TM_JOINT_R_ANKLE * 3 + c]);
    }
    int axis = 0;
    for (int c = 1; c < 3; c++)
        if (fabs(up[c]) > fabs(up[axis])) axis = c;
    int neg = up[axis] < 0;
    if (axis == 1 && !neg) return;
    size_t n = (size_t)m->n_frames * TM_JOINT_COUNT;
    for (size_t i = 0; i < n; i++) {
        float *p = m->pos + i * 3;
        float x = p[0], y = p[1], z = p[2];
        /* proper rotations only (determinant +1), so left stays left */
        if (axis == 1) { p[1] = -y; p[2] = -z; }                 /* -Y up */
        else if (axis == 2 && !neg) { p[1] = z; p[2] = -y; }     /* +Z up */
        else if (axis == 2) { p[1] = -z; p[2] = y; }             /* -Z up */
        else if (!neg) { p[0] = -y; p[1] = x; }                  /* +X up */
        else { p[0] = y; p[1] = -x; }                            /* -X up */
    }
}

static void base_name(const char *path, char *out, size_t size)
{
    const char *s = strrchr(path, '/');
    s = s ? s + 1 : path;
    snprintf(out, size, "%s", s);
    /* Only ".bvh" goes: "walk.3d" and "walk.3drun" must stay distinct. */
    char *dot = strrchr(out, '.');
    if (dot && dot != out && strcasecmp(dot, ".bvh") == 0) *dot = '\0';
}

tm_bvh_status_t tm_bvh_to_motion(const tm_bvh_t *bvh,
                                 const tm_bvh_options_t *options,
                                 const char *name, tm_motion3d_t *out,
                                 char *err, size_t err_size)
{
    if (!name) name = "bvh";
    if (!out || !bvh || bvh->n_frames < 1)
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                    "no motion to convert");
    memset(out, 0, sizeof *out);
    tm_bvh_map_t map;
    tm_bvh_status_t st = tm_bvh_map(bvh, &map, name, err, err_size);
    if (st) return st;
    float *pos = malloc((size_t)bvh->n_joints * 6 * sizeof *pos);
    if (!pos || tm_motion3d_alloc(out, bvh->n_frames)) {
        free(pos);
        return fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");
    }
    float *end = pos + (size_t)bvh->n_joints * 3;
    for (int f = 0; f < bvh->n_frames; f++) {
        tm_bvh_pose(bvh, f, pos, end);
        pose_canonical(bvh, &map, pos, end,
                       out->pos + (size_t)f * TM_JOINT_COUNT * 3);
    }
    free(pos);

    float scale = options ? options->unit_scale : 0.0f;
    if (!(scale > 0.0f) || !isfinite(scale)) {
        /* Bone lengths do not change with the pose, so frame 0 suffices. */
        float raw = tm_skeleton_height(out->pos, 3);
        scale = detect_unit(raw);
        if (scale == 0.0f) {
            tm_motion3d_free(out);
            return fail(err, err_size, TM_BVH_ERR_UNITS, name, 0,
                        "body height is %g file units, which is no plausible "
                        "height in m, cm, mm, inches or CMU units; give the "
                        "unit scale explicitly", raw);
        }
    }
    size_t n = (size_t)bvh->n_frames * TM_JOINT_COUNT * 3;
    for (size_t i = 0; i < n; i++) out->pos[i] *= scale;
    out->unit_scale = scale;
    out->fps = (float)(1.0 / bvh->frame_time);
    out->n_frames = bvh->n_frames;
    base_name(name, out->name, sizeof out->name);
    fix_up_axis(out);
    return TM_BVH_OK;
}

tm_bvh_status_t tm_bvh_load_motion(const char *path,
                                   const tm_bvh_options_t *options,
                                   tm_motion3d_t *out, char *err,
                                   size_t err_size)
{
    tm_bvh_t bvh;
    tm_bvh_status_t st = tm_bvh_load(&bvh, path, err, err_size);
    if (st) return st;
    st = tm_bvh_to_motion(&bvh, options, path, out, err, err_size);
    tm_bvh_free(&bvh);
    return st;
}

/* ---- the authors' planar ".3d" format ------------------------------------ */

/* 0-based node per canonical joint (see bvh.h); the head is the midpoint of
 * nodes 5 and 6 (head joint and head top), as for BVH files. */
static const int tm3d_node[TM_JOINT_COUNT] = {
    [TM_JOINT_ROOT] = 0,        [TM_JOINT_SPINE] = 2,
    [TM_JOINT_NECK] = 3,        [TM_JOINT_HEAD] = 4,
    [TM_JOINT_L_SHOULDER] = 7,  [TM_JOINT_L_ELBOW] = 8,
    [TM_JOINT_L_WRIST] = 9,     [TM_JOINT_R_SHOULDER] = 12,
    [TM_JOINT_R_ELBOW] = 13,    [TM_JOINT_R_WRIST] = 14,
    [TM_JOINT_L_HIP] = 16,      [TM_JOINT_L_KNEE] = 17,
    [TM_JOINT_L_ANKLE] = 18,    [TM_JOINT_R_HIP] = 21,
    [TM_JOINT_R_KNEE] = 22,     [TM_JOINT_R_ANKLE] = 23,
};
#define TM3D_HEAD_TOP 5

tm_bvh_status_t tm_tm3d_parse(const char *data, size_t size, const char *name,
                              float fps, tm_motion3d_t *out, char *err,
                              size_t err_size)
{
    if (!name) name = "3d";
    if (!out || (!data && size))
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                    "no buffer to parse");
    memset(out, 0, sizeof *out);
    if (err && err_size) err[0] = '\0';
    if (!(fps > 0.0f && fps <= 10000.0f)) fps = TM_TM3D_DEFAULT_FPS;
    tm_bvh_status_t st = check_lines(data, size, name, err, err_size);
    if (st) return st;

    /* Count the non-blank lines first so the array is allocated once. */
    long n_lines = 0;
    int blank = 1;
    for (size_t i = 0; i < size; i++) {
        if (data[i] == '\n') {
            if (!blank) n_lines++;
            blank = 1;
        } else if (!is_space(data[i])) {
            blank = 0;
        }
    }
    if (!blank) n_lines++;
    if (n_lines == 0)
        return fail(err, err_size, TM_BVH_ERR_TRUNCATED, name, 1,
                    "no frames in the file");
    if (n_lines > TM_BVH_MAX_FRAMES)
        return fail(err, err_size, TM_BVH_ERR_LIMIT, name, 0,
                    "%ld frames is above the limit of %d", n_lines,
                    TM_BVH_MAX_FRAMES);
    if (tm_motion3d_alloc(out, (int)n_lines))
        return fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");

    lexer_t lx = { data, data + size, 1, name, err, err_size };
    const int want = TM_TM3D_NODES * 3;
    float node[TM_TM3D_NODES * 3];
    double up = 0.0;
    for (long f = 0; f < n_lines; f++) {
        skip_space(&lx, 0);
        int line = lx.line, count = 0;
        for (;;) {
            skip_space(&lx, 1);
            if (lx.p >= lx.end || *lx.p == '\n') break;
            token_t t;
            char show[32];
            next_token(&lx, &t);
            double v;
            int r = tok_number(&t, &v);
            if (r) {
                st = fail(err, err_size, TM_BVH_ERR_VALUE, name, line,
                          "frame %ld value %d '%s' is not a %snumber", f,
                          count + 1, tok_show(&t, show, sizeof show),
                          r == -2 ? "finite " : "");
                goto fail;
            }
            if (count < want) node[count] = (float)v;
            count++;
        }
        if (count != want) {
            st = fail(err, err_size, TM_BVH_ERR_COUNT, name, line,
                      "frame %ld has %d values, expected %d (26 joints x 3)",
                      f, count, want);
            goto fail;
        }
        float *p = out->pos + (size_t)f * TM_JOINT_COUNT * 3;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            const float *q = node + tm3d_node[j] * 3;
            p[j * 3 + 0] = q[0];
            p[j * 3 + 1] = q[1];
            p[j * 3 + 2] = 0.0f; /* the files' z is projection noise */
        }
        const float *top = node + TM3D_HEAD_TOP * 3;
        p[TM_JOINT_HEAD * 3 + 0] = 0.5f * (p[TM_JOINT_HEAD * 3 + 0] + top[0]);
        p[TM_JOINT_HEAD * 3 + 1] = 0.5f * (p[TM_JOINT_HEAD * 3 + 1] + top[1]);
        up += p[TM_JOINT_HEAD * 3 + 1] -
              0.5 * (p[TM_JOINT_L_ANKLE * 3 + 1] + p[TM_JOINT_R_ANKLE * 3 + 1]);
    }
    /* Scale: the files are in canvas units; use a nominal stature.  Sign:
     * our 3D convention is +Y up, so flip when the head is at lower y. */
    double hsum = 0.0;
    for (long f = 0; f < n_lines; f++)
        hsum += tm_skeleton_height(out->pos + (size_t)f * TM_JOINT_COUNT * 3, 3);
    double raw = hsum / (double)n_lines;
    if (!(raw > 1e-6) || !isfinite(raw)) {
        st = fail(err, err_size, TM_BVH_ERR_VALUE, name, 0,
                  "the figure has no size (all joints at one point)");
        goto fail;
    }
    float scale = (float)(TM_MOTION_NOMINAL_HEIGHT / raw);
    float ysign = up < 0.0 ? -1.0f : 1.0f;
    size_t n = (size_t)n_lines * TM_JOINT_COUNT;
    for (size_t i = 0; i < n; i++) {
        out->pos[i * 3 + 0] *= scale;
        out->pos[i * 3 + 1] *= scale * ysign;
    }
    out->unit_scale = scale;
    out->fps = fps;
    out->planar = 1;
    base_name(name, out->name, sizeof out->name);
    return TM_BVH_OK;
fail:
    tm_motion3d_free(out);
    return st;
}

tm_bvh_status_t tm_tm3d_load(const char *path, float fps, tm_motion3d_t *out,
                             char *err, size_t err_size)
{
    if (!path || !out)
        return fail(err, err_size, TM_BVH_ERR_ARGUMENT, "3d", 0,
                    "no file name");
    memset(out, 0, sizeof *out);
    char *buf;
    size_t size;
    tm_bvh_status_t st = read_file(path, TM_BVH_MAX_FILE, &buf, &size, err,
                                   err_size);
    if (st) return st;
    st = tm_tm3d_parse(buf, size, path, fps, out, err, err_size);
    free(buf);
    return st;
}
