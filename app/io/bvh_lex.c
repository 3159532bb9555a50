/* bvh_lex.c — the motion-capture importer's shared tokenizer, one-line
 * error messages and file reading (bvh_internal.h), and the status texts
 * of bvh.h.
 *
 * The tokenizer reads a (pointer, end) pair: bytes need no NUL terminator
 * and are never read past the end.  Offline code: tm_bvh_read_file
 * allocates.  Depends on bvh.h, tm_status.h, libc, libm. */
#include "bvh_internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "tm_status.h"

TM_STATUS_TEXT_DEFINE(tm_bvh_status_text, tm_bvh_status_t, TM_BVH_STATUS_LIST)

/* ---- errors --------------------------------------------------------------- */

tm_bvh_status_t tm_bvh_fail(char *err, size_t err_size, tm_bvh_status_t st,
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


int tm_bvh_is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' ||
           c == '\v';
}

/* Before any parsing: refuse NUL bytes (binary data) and over-long lines,
 * so later code can assume both away. */
tm_bvh_status_t tm_bvh_check_lines(const char *data, size_t size,
                                   const char *name, char *err,
                                   size_t err_size)
{
    int line = 1;
    size_t start = 0;
    for (size_t i = 0; i < size; i++) {
        if (data[i] == '\0')
            return tm_bvh_fail(err, err_size, TM_BVH_ERR_SYNTAX, name, line,
                               "binary data (NUL byte) in a text file");
        if (data[i] == '\n') {
            line++;
            start = i + 1;
        } else if (i - start >= TM_BVH_MAX_LINE) {
            return tm_bvh_fail(err, err_size, TM_BVH_ERR_LIMIT, name, line,
                               "line longer than %d bytes", TM_BVH_MAX_LINE);
        }
        if (line >= 0x7fffffff - 1)
            return tm_bvh_fail(err, err_size, TM_BVH_ERR_LIMIT, name, line,
                               "too many lines");
    }
    return TM_BVH_OK;
}

/* Skips white space (counting lines); stops at a newline if stop_at_eol. */
void tm_bvh_skip_space(tm_bvh_lexer_t *lx, int stop_at_eol)
{
    while (lx->p < lx->end && tm_bvh_is_space(*lx->p)) {
        if (*lx->p == '\n') {
            if (stop_at_eol) return;
            lx->line++;
        }
        lx->p++;
    }
}

/* The line to name when the data ends: the last line, not the empty one
 * after a final newline. */
int tm_bvh_eof_line(const tm_bvh_lexer_t *lx, const char *start)
{
    if (lx->line > 1 && lx->end > start && lx->end[-1] == '\n')
        return lx->line - 1;
    return lx->line;
}

/* Next token; braces are tokens of their own.  Returns 0 at end of data. */
int tm_bvh_next_token(tm_bvh_lexer_t *lx, tm_bvh_token_t *t)
{
    tm_bvh_skip_space(lx, 0);
    if (lx->p >= lx->end) {
        t->s = lx->end;
        t->len = 0;
        t->line = tm_bvh_eof_line(lx, lx->end - 1);
        return 0;
    }
    t->s = lx->p;
    t->line = lx->line;
    if (*lx->p == '{' || *lx->p == '}') {
        lx->p++;
    } else {
        while (lx->p < lx->end && !tm_bvh_is_space(*lx->p) && *lx->p != '{' &&
               *lx->p != '}')
            lx->p++;
    }
    t->len = (size_t)(lx->p - t->s);
    return 1;
}

int tm_bvh_tok_is(const tm_bvh_token_t *t, const char *word)
{
    size_t n = strlen(word);
    if (t->len != n) return 0;
    for (size_t i = 0; i < n; i++)
        if (tolower((unsigned char)t->s[i]) != tolower((unsigned char)word[i]))
            return 0;
    return 1;
}

/* Copies a token for messages, shortened and with unprintables replaced. */
const char *tm_bvh_tok_show(const tm_bvh_token_t *t, char *buf, size_t size)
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

/* Parses a finite decimal number within ±1e30.  0 on success, -1 when it is
 * not a number, -2 when not finite, -3 when beyond ±1e30. */
int tm_bvh_tok_number(const tm_bvh_token_t *t, double *out)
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
    /* Values beyond ±1e30 are out of range (near float's limit they
     * would become inf after conversion). */
    if (fabs(v) > 1e30) return -3;
    *out = v;
    return 0;
}

int tm_bvh_tok_int(const tm_bvh_token_t *t, long *out)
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

/* Reads a whole file into a malloc'd buffer, bounded by max bytes. */
tm_bvh_status_t tm_bvh_read_file(const char *path, size_t max, char **out,
                                 size_t *out_size, char *err, size_t err_size)
{
    *out = NULL;
    *out_size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_IO, path, 0,
                           "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_NOMEM, path, 0, "out of memory");
    }
    for (;;) {
        if (n == cap) {
            if (cap >= max) {
                free(buf);
                fclose(f);
                return tm_bvh_fail(err, err_size, TM_BVH_ERR_LIMIT, path, 0,
                                   "file larger than %zu bytes", max);
            }
            size_t ncap = cap * 2 > max ? max : cap * 2;
            char *nb = realloc(buf, ncap);
            if (!nb) {
                free(buf);
                fclose(f);
                return tm_bvh_fail(err, err_size, TM_BVH_ERR_NOMEM, path, 0,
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
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_IO, path, 0, "read error");
    }
    *out = buf;
    *out_size = n;
    return TM_BVH_OK;
}

void tm_bvh_base_name(const char *path, char *out, size_t size)
{
    const char *s = strrchr(path, '/');
    s = s ? s + 1 : path;
    snprintf(out, size, "%s", s);
    /* Only ".bvh" goes: "walk.3d" and "walk.3drun" must stay distinct. */
    char *dot = strrchr(out, '.');
    if (dot && dot != out && strcasecmp(dot, ".bvh") == 0) *dot = '\0';
}
