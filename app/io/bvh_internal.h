/* bvh_internal.h — what the motion-capture importer's files share
 * (bvh_lex.c, bvh_parse.c, bvh_fk.c, joint_names.c, bvh_units.c, tm3d.c);
 * not for use outside app/io/.
 *
 * The tokenizer works over a (pointer, end) pair, so it handles bytes that
 * are not NUL-terminated (fuzzing) and never reads past the end.  Every
 * failure goes through tm_bvh_fail, which writes one line "name:line:
 * message" (or "name: message" when line is 0).  Depends on bvh.h, libc. */
#ifndef TM_BVH_INTERNAL_H
#define TM_BVH_INTERNAL_H

#include <stddef.h>

#include "bvh.h"

typedef struct {
    const char *p, *end;
    int line;
    const char *name;
    char *err;
    size_t err_size;
} tm_bvh_lexer_t;

typedef struct {
    const char *s;
    size_t len;
    int line;
} tm_bvh_token_t;

/* Writes the one-line message and returns st. */
tm_bvh_status_t tm_bvh_fail(char *err, size_t err_size, tm_bvh_status_t st,
                            const char *name, int line, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));

int tm_bvh_is_space(char c);
/* Refuses NUL bytes and lines longer than TM_BVH_MAX_LINE. */
tm_bvh_status_t tm_bvh_check_lines(const char *data, size_t size,
                                   const char *name, char *err,
                                   size_t err_size);
/* Skips white space (counting lines); stops at a newline if stop_at_eol. */
void tm_bvh_skip_space(tm_bvh_lexer_t *lx, int stop_at_eol);
/* The line to name when the data ends. */
int tm_bvh_eof_line(const tm_bvh_lexer_t *lx, const char *start);
/* Next token; braces are tokens of their own.  0 at the end of the data. */
int tm_bvh_next_token(tm_bvh_lexer_t *lx, tm_bvh_token_t *t);
/* Case-insensitive comparison with a word. */
int tm_bvh_tok_is(const tm_bvh_token_t *t, const char *word);
/* The token for messages, shortened, unprintables replaced. */
const char *tm_bvh_tok_show(const tm_bvh_token_t *t, char *buf, size_t size);
/* 0: a finite number; -1: not a number; -2: not finite or beyond float. */
int tm_bvh_tok_number(const tm_bvh_token_t *t, double *out);
int tm_bvh_tok_int(const tm_bvh_token_t *t, long *out);
/* Reads a whole file into a malloc'd buffer of at most max bytes. */
tm_bvh_status_t tm_bvh_read_file(const char *path, size_t max, char **out,
                                 size_t *out_size, char *err,
                                 size_t err_size);
/* The file name without folders and without a ".bvh" extension. */
void tm_bvh_base_name(const char *path, char *out, size_t size);

#endif
