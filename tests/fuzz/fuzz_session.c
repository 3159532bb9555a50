/* fuzz_session.c — libFuzzer target for the session file loader
 * (app/doc/session.c): the bytes are served as the file through the fs ops
 * table, so no disk is touched; a load either succeeds and leaves a
 * consistent document or fails with a sentence. */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doc/doc.h"
#include "doc/session.h"

static const uint8_t *in_data;
static size_t in_size, in_pos;

static int m_open(const char *p, int f, int m) { (void)p; (void)f; (void)m; in_pos = 0; return 3; }
static ssize_t m_read(int fd, void *b, size_t n)
{
    (void)fd;
    size_t k = in_size - in_pos < n ? in_size - in_pos : n;
    memcpy(b, in_data + in_pos, k);
    in_pos += k;
    return (ssize_t)k;
}
static ssize_t m_write(int fd, const void *b, size_t n) { (void)fd; (void)b; return (ssize_t)n; }
static int m_fsync(int fd) { (void)fd; return 0; }
static int m_close(int fd) { (void)fd; return 0; }
static int m_rename(const char *a, const char *b) { (void)a; (void)b; return 0; }
static int m_unlink(const char *a) { (void)a; return 0; }
static const tm_fs_ops_t mem_ops = { m_open, m_read, m_write, m_fsync, m_close, m_rename, m_unlink, NULL, NULL };

static tm_doc_t doc;
static tm_session_scratch_t sc;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    in_data = data;
    in_size = size;
    tm_doc_init(&doc);
    tm_session_status_t st = tm_session_load("fuzz.tmsn", &doc, &mem_ops, &sc, err, sizeof err);
    if (st != TM_SESSION_OK && !strstr(err, "fuzz.tmsn")) abort();
    char why[256];
    if (tm_doc_check(&doc, why, sizeof why) != 0) abort();
    return 0;
}
