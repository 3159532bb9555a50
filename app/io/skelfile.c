/* skelfile.c — minimal validating JSON reader/writer for skeletons.  See
 * skelfile.h.  A hand-written recursive-descent reader over a bounded
 * buffer: every read is checked against the end; nesting is bounded. */
#include "skelfile.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define SKEL_COORD_MAX 1e7

typedef struct {
    const char *p, *end, *start;
    const char *name;
    char *err;
    size_t err_size;
    tm_skelfile_status_t st;
} reader_t;

static int reader_line(const reader_t *r)
{
    int line = 1;
    for (const char *q = r->start; q < r->p && q < r->end; q++)
        if (*q == '\n') line++;
    return line;
}

static int fail(reader_t *r, tm_skelfile_status_t st, const char *fmt, ...)
{
    if (r->st != TM_SKELFILE_OK) return -1;   /* keep the first error */
    r->st = st;
    if (r->err && r->err_size) {
        int k = snprintf(r->err, r->err_size, "%s:%d: ", r->name, reader_line(r));
        if (k >= 0 && (size_t)k < r->err_size) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(r->err + k, r->err_size - (size_t)k, fmt, ap);
            va_end(ap);
        }
    }
    return -1;
}

static void skip_ws(reader_t *r)
{
    while (r->p < r->end && (*r->p == ' ' || *r->p == '\t' || *r->p == '\n' ||
                             *r->p == '\r'))
        r->p++;
}

/* Consumes character c after whitespace, or fails naming what was meant. */
static int expect(reader_t *r, char c, const char *what)
{
    skip_ws(r);
    if (r->p >= r->end)
        return fail(r, TM_SKELFILE_ERR_SYNTAX, "file ends where %s was expected", what);
    if (*r->p != c)
        return fail(r, TM_SKELFILE_ERR_SYNTAX, "expected %s, found '%c'", what,
                    (*r->p >= 32 && *r->p < 127) ? *r->p : '?');
    r->p++;
    return 0;
}

static int peek(reader_t *r)
{
    skip_ws(r);
    return r->p < r->end ? (unsigned char)*r->p : -1;
}

/* A string into out (bytes beyond out_size − 1 are an error). */
static int read_string(reader_t *r, char *out, size_t out_size)
{
    if (expect(r, '"', "a string") < 0) return -1;
    size_t n = 0;
    while (r->p < r->end && *r->p != '"') {
        char c = *r->p++;
        if ((unsigned char)c < 32)
            return fail(r, TM_SKELFILE_ERR_SYNTAX, "control character in a string");
        if (c == '\\') {
            if (r->p >= r->end) break;
            char e = *r->p++;
            switch (e) {
            case '"': case '\\': case '/': c = e; break;
            case 'n': c = '\n'; break;
            case 't': c = '\t'; break;
            case 'r': c = '\r'; break;
            case 'b': c = '\b'; break;
            case 'f': c = '\f'; break;
            case 'u':
                /* Joint ids are ASCII; \u escapes are only skipped over. */
                for (int i = 0; i < 4; i++) {
                    if (r->p >= r->end || !strchr("0123456789abcdefABCDEF", *r->p) || !*r->p)
                        return fail(r, TM_SKELFILE_ERR_SYNTAX, "bad \\u escape");
                    r->p++;
                }
                c = '?';
                break;
            default:
                return fail(r, TM_SKELFILE_ERR_SYNTAX, "bad escape '\\%c'",
                            (e >= 32 && e < 127) ? e : '?');
            }
        }
        if (out) {
            if (n + 1 >= out_size)
                return fail(r, TM_SKELFILE_ERR_SYNTAX, "name too long");
            out[n++] = c;
        }
    }
    if (r->p >= r->end)
        return fail(r, TM_SKELFILE_ERR_SYNTAX, "file ends inside a string");
    r->p++;
    if (out) out[n] = 0;
    return 0;
}

static int read_number(reader_t *r, double *out)
{
    skip_ws(r);
    char tok[64];
    size_t n = 0;
    while (r->p < r->end && strchr("+-0123456789.eE", *r->p) && *r->p) {
        if (n + 1 >= sizeof tok)
            return fail(r, TM_SKELFILE_ERR_VALUE, "number too long");
        tok[n++] = *r->p++;
    }
    tok[n] = 0;
    if (n == 0) return fail(r, TM_SKELFILE_ERR_VALUE, "expected a number");
    char *e;
    errno = 0;
    double v = strtod(tok, &e);
    if (*e || errno == ERANGE)
        return fail(r, TM_SKELFILE_ERR_VALUE, "bad number '%s'", tok);
    /* strtod also takes "inf", "nan" and hex; the charset above keeps
     * those out, and this keeps absurd coordinates out. */
    if (!isfinite(v) || fabs(v) > SKEL_COORD_MAX)
        return fail(r, TM_SKELFILE_ERR_VALUE, "coordinate %s out of range", tok);
    *out = v;
    return 0;
}

static int skip_value(reader_t *r, int depth)
{
    if (depth > TM_SKELFILE_MAX_DEPTH)
        return fail(r, TM_SKELFILE_ERR_LIMIT, "nested too deep");
    int c = peek(r);
    if (c == '"') return read_string(r, NULL, 0);
    if (c == '{' || c == '[') {
        char close = c == '{' ? '}' : ']';
        r->p++;
        if (peek(r) == close) { r->p++; return 0; }
        for (;;) {
            if (c == '{') {
                if (read_string(r, NULL, 0) < 0 || expect(r, ':', "':'") < 0) return -1;
            }
            if (skip_value(r, depth + 1) < 0) return -1;
            int d = peek(r);
            if (d == ',') { r->p++; continue; }
            return expect(r, close, close == '}' ? "',' or '}'" : "',' or ']'");
        }
    }
    static const char *const words[] = { "true", "false", "null" };
    for (int i = 0; i < 3; i++) {
        size_t len = strlen(words[i]);
        if ((size_t)(r->end - r->p) >= len && memcmp(r->p, words[i], len) == 0) {
            r->p += len;
            return 0;
        }
    }
    double v;
    return read_number(r, &v);
}

static int find_joint(const char *id)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (strcmp(id, tm_skeleton_joint_id((tm_joint_t)j)) == 0) return j;
    return -1;
}

static int read_joints(reader_t *r, tm_sketch_skeleton_t *out)
{
    if (expect(r, '{', "'{' to open \"joints\"") < 0) return -1;
    if (peek(r) == '}') { r->p++; return 0; }
    for (;;) {
        char id[32];
        if (read_string(r, id, sizeof id) < 0) return -1;
        int j = find_joint(id);
        if (j < 0) return fail(r, TM_SKELFILE_ERR_JOINT, "unknown joint \"%s\"", id);
        if (out->placed[j])
            return fail(r, TM_SKELFILE_ERR_JOINT, "joint \"%s\" given twice", id);
        double x, y;
        if (expect(r, ':', "':'") < 0 || expect(r, '[', "'[' before the coordinates") < 0 ||
            read_number(r, &x) < 0 || expect(r, ',', "',' between x and y") < 0 ||
            read_number(r, &y) < 0 ||
            expect(r, ']', "']' after x and y (a joint has two coordinates)") < 0)
            return -1;
        out->joints[j][0] = (float)x;
        out->joints[j][1] = (float)y;
        out->placed[j] = 1;
        int d = peek(r);
        if (d == ',') { r->p++; continue; }
        return expect(r, '}', "',' or '}'");
    }
}

tm_skelfile_status_t tm_skelfile_parse(const char *data, size_t size,
                                       const char *name,
                                       tm_sketch_skeleton_t *out, char *err,
                                       size_t err_size)
{
    if (err && err_size) err[0] = 0;
    if (!name) name = "skeleton";
    reader_t r = { data, data + size, data, name, err, err_size, TM_SKELFILE_OK };
    if (!data || !out) {
        fail(&r, TM_SKELFILE_ERR_ARGUMENT, "bad argument");
        return r.st;
    }
    memset(out, 0, sizeof *out);
    if (size > TM_SKELFILE_MAX_BYTES) {
        fail(&r, TM_SKELFILE_ERR_LIMIT, "file larger than %d bytes", TM_SKELFILE_MAX_BYTES);
        return r.st;
    }
    int have = 0;
    if (expect(&r, '{', "'{' at the start") < 0) goto out;
    if (peek(&r) != '}') {
        for (;;) {
            char key[64];
            if (read_string(&r, key, sizeof key) < 0 || expect(&r, ':', "':'") < 0)
                goto out;
            if (strcmp(key, "joints") == 0) {
                if (have) { fail(&r, TM_SKELFILE_ERR_SYNTAX, "\"joints\" given twice"); goto out; }
                have = 1;
                if (read_joints(&r, out) < 0) goto out;
            } else if (skip_value(&r, 1) < 0) {
                goto out;
            }
            if (peek(&r) == ',') { r.p++; continue; }
            break;
        }
    }
    if (expect(&r, '}', "',' or '}'") < 0) goto out;
    skip_ws(&r);
    if (r.p != r.end) { fail(&r, TM_SKELFILE_ERR_SYNTAX, "unexpected bytes after the end"); goto out; }
    if (!have) { fail(&r, TM_SKELFILE_ERR_JOINT, "no \"joints\" object"); goto out; }
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (!out->placed[j]) {
            fail(&r, TM_SKELFILE_ERR_JOINT, "joint \"%s\" is missing",
                 tm_skeleton_joint_id((tm_joint_t)j));
            goto out;
        }
out:
    if (r.st != TM_SKELFILE_OK) memset(out, 0, sizeof *out);
    return r.st;
}

tm_skelfile_status_t tm_skelfile_load(const char *path,
                                      tm_sketch_skeleton_t *out, char *err,
                                      size_t err_size)
{
    if (err && err_size) err[0] = 0;
    if (!path || !out) return TM_SKELFILE_ERR_ARGUMENT;
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (err) snprintf(err, err_size, "%s: cannot open: %s", path, strerror(errno));
        return TM_SKELFILE_ERR_IO;
    }
    char buf[TM_SKELFILE_MAX_BYTES + 1];
    size_t n = fread(buf, 1, sizeof buf, f);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        if (err) snprintf(err, err_size, "%s: cannot read the file", path);
        return TM_SKELFILE_ERR_IO;
    }
    if (n > TM_SKELFILE_MAX_BYTES) {
        if (err) snprintf(err, err_size, "%s: file larger than %d bytes", path,
                          TM_SKELFILE_MAX_BYTES);
        return TM_SKELFILE_ERR_LIMIT;
    }
    return tm_skelfile_parse(buf, n, path, out, err, err_size);
}

/* ---- writing ---------------------------------------------------------------- */
size_t tm_skelfile_format_skeleton(char *buf, size_t size,
                                   const tm_sketch_skeleton_t *s)
{
    size_t n = 0;
    char dummy[1];
    if (!buf || size == 0) { buf = dummy; size = 1; }
#define TM_PUT(...)                                                          \
    do {                                                                     \
        int k_ = snprintf(buf + (n < size ? n : size - 1),                   \
                          n < size ? size - n : 1, __VA_ARGS__);             \
        if (k_ > 0) n += (size_t)k_;                                         \
    } while (0)
    TM_PUT("{\"joints\": {");
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        TM_PUT("%s\"%s\": [%.3f, %.3f]", j ? ", " : "",
               tm_skeleton_joint_id((tm_joint_t)j), (double)s->joints[j][0],
               (double)s->joints[j][1]);
    TM_PUT("}}");
#undef TM_PUT
    return n;
}

int tm_skelfile_write_frames(FILE *f, const tm_sketch_skeleton_t *frames, int n)
{
    if (!f || (n > 0 && !frames) || n < 0) return -1;
    char line[1024];
    if (fputs("{\"frames\": [", f) < 0) return -1;
    for (int i = 0; i < n; i++) {
        size_t k = tm_skelfile_format_skeleton(line, sizeof line, &frames[i]);
        if (k >= sizeof line) return -1;
        if (fprintf(f, "%s\n  %s", i ? "," : "", line) < 0) return -1;
    }
    if (fputs(n ? "\n]}\n" : "]}\n", f) < 0) return -1;
    return 0;
}
