/* test_export.c — "Save" end to end: six frames drawn with the emulated pen,
 * the Save button, and the files that come out: the GIF decodes (giflib)
 * to six frames of the right size and delays, the PNGs read back (libpng),
 * the SVGs parse (expat) and hold one path per stroke.  An export to a
 * missing folder or a full disk fails with a sentence, leaves no partial
 * folder, and the session file is untouched. */
#include "tm_test.h"

#include <dirent.h>
#include <errno.h>
#include <expat.h>
#include <fcntl.h>
#include <gif_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "e2e_rig.h"
#include "doc/export.h"
#include "golden.h"

static tm_app_t app;

static long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    if (!d) return -1;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Six frames of a figure whose arm swings, drawn and copied with the pen. */
static void draw_six_frames(rig_t *r, const char *rec)
{
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    assert_non_null(w);
    evemu_writer_set_frame_ms(w, 5);
    float body[] = { 300, 200, 300, 380 };
    rec_circle(r, w, 300, 160, 40, 0.5f, 0.8f);
    rec_poly(r, w, body, 2, 0.8f, 0.6f);
    for (int f = 0; f < 6; f++) {
        if (f) rec_tap(r, w, TM_BTN_DUP);
        float arm[] = { 300, 240, 360 - 25.0f * (float)f, 300 + 10.0f * (float)f };
        rec_poly(r, w, arm, 2, 0.7f, 0.7f);
    }
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(r, rec);
    rig_play(r);
}

typedef struct { int paths, svgs, depth, max_depth; } svg_count_t;
static void XMLCALL svg_start(void *ud, const XML_Char *name, const XML_Char **attrs)
{
    svg_count_t *c = ud;
    if (!strcmp(name, "svg")) c->svgs++;
    if (!strcmp(name, "path"))
        for (int i = 0; attrs[i]; i += 2)
            if (!strcmp(attrs[i], "d") && attrs[i + 1][0] == 'M' && strchr(attrs[i + 1], 'C')) c->paths++;
    if (++c->depth > c->max_depth) c->max_depth = c->depth;
}
static void XMLCALL svg_end(void *ud, const XML_Char *name) { (void)name; ((svg_count_t *)ud)->depth--; }

static int parse_svg(const char *path, svg_count_t *c)
{
    static char buf[1 << 20];
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    XML_Parser p = XML_ParserCreate(NULL);
    memset(c, 0, sizeof *c);
    XML_SetUserData(p, c);
    XML_SetElementHandler(p, svg_start, svg_end);
    int ok = XML_Parse(p, buf, (int)n, 1) == XML_STATUS_OK;
    XML_ParserFree(p);
    return ok ? 0 : -1;
}

static void test_save_six_frames(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("export");
    char out[600], session[600], rec[600];
    snprintf(out, sizeof out, "%s/usb", dir);
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    snprintf(rec, sizeof rec, "%s/six.evemu", dir);
    mkdir(out, 0755);
    rig_t r;
    tm_app_config_t cfg = { .session_path = session, .autosave = 1, .export_folder = out, .export_size = 300 };
    rig_open(&r, &app, &cfg, NULL);
    draw_six_frames(&r, rec);
    assert_int_equal(tm_doc_frame_count(&app.doc), 6);
    /* tap Save and wait for the child process */
    char tap[600];
    snprintf(tap, sizeof tap, "%s/tap.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(tap, evemu_desc_pen());
    rec_tap(&r, w, TM_BTN_SAVE);
    evemu_writer_close(w);
    rig_load(&r, tap);
    rig_play(&r);
    for (int i = 0; i < 2000 && app.export.running; i++) { usleep(5000); rig_frame(&r); }
    assert_false(app.export.running);
    assert_true(app.export.job.ok);
    assert_non_null(strstr(app.msg.text, "Saved"));
    const char *made = app.export.job.result;
    assert_non_null(strstr(made, "/tracemove-"));
    assert_int_equal(count_entries(out), 1);            /* no partial folder left */

    char p[900];
    snprintf(p, sizeof p, "%s/animation.gif", made);
    int gerr;
    GifFileType *g = DGifOpenFileName(p, &gerr);
    assert_non_null(g);
    assert_int_equal(DGifSlurp(g), GIF_OK);
    assert_int_equal(g->ImageCount, 6);
    assert_int_equal(g->SWidth, 300);
    assert_int_equal(g->SHeight, 300);
    int total = 0;
    for (int i = 0; i < 6; i++) {
        GraphicsControlBlock gcb;
        assert_int_equal(DGifSavedExtensionToGCB(g, i, &gcb), GIF_OK);
        assert_int_equal(gcb.DelayTime, tm_export_gif_delay(12, i));
        assert_in_range(gcb.DelayTime, 8, 9);
        total += gcb.DelayTime;
        assert_int_equal(g->SavedImages[i].ImageDesc.Width, 300);
    }
    assert_int_equal(total, 50);                        /* 6 frames at 12 fps = 0.5 s */
    /* the last frame differs from the first where the arm moved */
    int differ = 0;
    for (int k = 0; k < 300 * 300; k++) differ += g->SavedImages[0].RasterBits[k] != g->SavedImages[5].RasterBits[k];
    assert_true(differ > 100);
    DGifCloseFile(g, &gerr);

    for (int i = 1; i <= 6; i++) {
        uint32_t *px;
        int pw, ph;
        snprintf(p, sizeof p, "%s/frame-%03d.png", made, i);
        assert_int_equal(golden_read_png(p, &px, &pw, &ph), 0);
        assert_int_equal(pw, 300);
        int dark = 0;
        for (int k = 0; k < pw * ph; k++) dark += (px[k] & 0xff) < 128;
        assert_true(dark > 200);
        free(px);
        snprintf(p, sizeof p, "%s/frame-%03d.svg", made, i);
        svg_count_t c;
        assert_int_equal(parse_svg(p, &c), 0);
        assert_int_equal(c.svgs, 1);
        assert_int_equal(c.paths, (int)tm_doc_frame_at(&app.doc, (uint32_t)i - 1)->n);
    }
    rig_close(&r);
}

static void test_missing_folder_keeps_session(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("export-missing");
    char session[600], rec[600], gone[600];
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    snprintf(rec, sizeof rec, "%s/r.evemu", dir);
    snprintf(gone, sizeof gone, "%s/usb-stick-not-plugged", dir);
    rig_t r;
    tm_app_config_t cfg = { .session_path = session, .autosave = 1, .export_folder = gone };
    rig_open(&r, &app, &cfg, NULL);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    float line[] = { 100, 100, 400, 300 };
    rec_poly(&r, w, line, 2, 0.5f, 0.5f);
    rec_tap(&r, w, TM_BTN_SAVE);
    evemu_writer_close(w);
    rig_load(&r, rec);
    rig_play(&r);
    for (int i = 0; i < 2000 && app.export.running; i++) { usleep(5000); rig_frame(&r); }
    assert_false(app.export.job.ok);
    assert_non_null(strstr(app.msg.text, gone));
    assert_non_null(strstr(app.msg.text, "kept"));
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 1);
    assert_true(file_size(session) > 32);               /* the session was saved, and stays */
    rig_close(&r);
}

/* ---- a full disk: every write after the first few kilobytes fails --------- */
static long budget;
static ssize_t full_write(int fd, const void *b, size_t n)
{
    if (budget <= 0) { errno = ENOSPC; return -1; }
    if ((long)n > budget) n = (size_t)budget;
    budget -= (long)n;
    return write(fd, b, n);
}
static int p_open(const char *p, int f, int m) { return open(p, f, m); }
static int p_rename(const char *a, const char *b) { return rename(a, b); }
static int p_mkdir(const char *p, int m) { return mkdir(p, (mode_t)m); }

static void test_full_disk_fails_cleanly(void **st)
{
    (void)st;
    static tm_doc_t doc;
    tm_doc_init(&doc);
    for (int f = 0; f < 6; f++) {
        if (f) tm_doc_frame_duplicate(&doc);
        tm_sample_t a = { 100, 100 + 50.0f * (float)f, 0.6f, 0 };
        tm_doc_draw_begin(&doc, a, 4);
        for (int i = 1; i < 60; i++) {
            tm_sample_t b = { 100 + 6.0f * (float)i, a.y + (float)(i % 5), 0.6f, (uint32_t)i };
            int added;
            tm_doc_draw_add(&doc, b, &added);
        }
        tm_stroke_id_t id;
        tm_doc_draw_end(&doc, &id);
    }
    const tm_fs_ops_t full = { p_open, read, full_write, fsync, close, p_rename, unlink, p_mkdir, rmdir };
    const char *dir = tm_test_tmpdir("export-full");
    char out[600], made[800], err[800];
    snprintf(out, sizeof out, "%s/usb", dir);
    mkdir(out, 0755);
    /* how many bytes a whole export takes, so the disk can fill anywhere */
    char probe[600];
    snprintf(probe, sizeof probe, "%s/probe", dir);
    mkdir(probe, 0755);
    tm_export_opts_t po = { probe, TM_EXPORT_ALL, 300, 1700000000, NULL };
    assert_int_equal(tm_export_run(&doc, &po, made, sizeof made, err, sizeof err), 0);
    long total = 0;
    DIR *d = opendir(made);
    struct dirent *e;
    while ((e = readdir(d))) {
        char f[1200];
        snprintf(f, sizeof f, "%s/%s", made, e->d_name);
        if (e->d_name[0] != '.') total += file_size(f);
    }
    closedir(d);
    assert_true(total > 1000);
    const long budgets[] = { 0, 100, total / 4, total / 2, total - 1 };
    for (unsigned k = 0; k < sizeof budgets / sizeof budgets[0]; k++) {
        budget = budgets[k];
        tm_export_opts_t o = { out, TM_EXPORT_ALL, 300, 1700000000, &full };
        assert_int_equal(tm_export_run(&doc, &o, made, sizeof made, err, sizeof err), -1);
        assert_non_null(strstr(err, strerror(ENOSPC)));
        assert_non_null(strstr(err, out));
        assert_int_equal(count_entries(out), 0);         /* nothing half-written stays */
    }
    /* with room, the same export works, and a second one does not collide */
    tm_export_opts_t o = { out, TM_EXPORT_ALL, 300, 1700000000, NULL };
    char made2[800];
    assert_int_equal(tm_export_run(&doc, &o, made, sizeof made, err, sizeof err), 0);
    assert_int_equal(tm_export_run(&doc, &o, made2, sizeof made2, err, sizeof err), 0);
    assert_string_not_equal(made, made2);
    assert_int_equal(count_entries(out), 2);
    assert_int_equal(count_entries(made), 13);           /* gif + 6 png + 6 svg */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_save_six_frames),
        cmocka_unit_test(test_missing_folder_keeps_session),
        cmocka_unit_test(test_full_disk_fails_cleanly),
    };
    return cmocka_run_group_tests_name("export", tests, NULL, NULL);
}
