/* save.c — the session file (saved on demand, after TM_AUTOSAVE_MS of
 * quiet, and on exit), with each frame's skeleton; and "Save", which
 * exports GIF, PNG and SVG to the export folder from a child process so
 * the codecs' allocations never touch the station's own heap. */
#include "app_internal.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

/* The frames' skeletons travel with the session file.  Their joints are
 * bounded like the strokes (the page plus TM_DOC_COORD_MARGIN), on screen as
 * in the file, so what is saved is what the station shows and reloads. */
void app_skeletons_to_io(tm_app_t *app)
{
    tm_session_skeletons_t *k = &app->io.skel;
    memset(k->has, 0, sizeof k->has);
    for (uint32_t f = 0; f < app->doc.n_frames; f++) {
        tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app->moving.anim, &app->doc, f);
        if (!sk) continue;
        k->has[f] = 1;
        k->placed[f] = 0;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            tm_doc_bound_point(&sk->joints[j][0], &sk->joints[j][1]);
            if (sk->placed[j]) k->placed[f] |= 1u << j;
            k->joints[f][j][0] = sk->joints[j][0];
            k->joints[f][j][1] = sk->joints[j][1];
        }
    }
}

void app_skeletons_from_io(tm_app_t *app)
{
    const tm_session_skeletons_t *k = &app->io.skel;
    for (uint32_t f = 0; f < app->doc.n_frames; f++) {
        if (!k->has[f]) continue;
        tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&app->moving.anim, &app->doc, f);
        for (int j = 0; sk && j < TM_JOINT_COUNT; j++) {
            sk->placed[j] = (k->placed[f] >> j) & 1u;
            sk->joints[j][0] = k->joints[f][j][0];
            sk->joints[j][1] = k->joints[f][j][1];
        }
    }
}

/* FNV-1a over the current frame's skeleton (joints and placed flags). */
static uint32_t skeleton_hash(const tm_sketch_skeleton_t *sk)
{
    uint32_t h = 2166136261u;
    if (!sk) return 0;
    const uint8_t *b = (const uint8_t *)sk->joints;
    for (size_t i = 0; i < sizeof sk->joints; i++) h = (h ^ b[i]) * 16777619u;
    for (int j = 0; j < TM_JOINT_COUNT; j++) h = (h ^ (uint8_t)sk->placed[j]) * 16777619u;
    return h | 1u;
}

/* A skeleton edit that did not bump the document's change count (a guess
 * from the hint, say) is still a change to save: the current frame's
 * skeleton is compared with the last tick's, on the same frame only. */
void app_skeleton_watch(tm_app_t *app)
{
    if (app->kiosk.attract || !app->doc.n_frames) return;
    tm_frame_id_t f = app->doc.order[app->doc.cur];
    uint32_t h = skeleton_hash(tm_animate_skeleton(&app->moving.anim, &app->doc, app->doc.cur));
    if (f == app->save.skel_frame && h != app->save.skel_hash) app->doc.changes++;
    app->save.skel_frame = f;
    app->save.skel_hash = h;
}

void app_save_now(tm_app_t *app)
{
    if (!app->cfg.session_path) return;
    char err[400];
    app_skeletons_to_io(app);
    if (tm_session_save(app->cfg.session_path, &app->doc, &tm_fs_posix, &app->io, err, sizeof err)
        == TM_SESSION_OK)
        app->save.saved_changes = app->doc.changes;
    else {
        tm_app_say(app, err);
        /* try again later, not every frame */
        app->save.saved_changes = app->doc.changes;
        app->save.last_seen_changes = app->doc.changes - 1;
    }
}

void tm_app_shutdown(tm_app_t *app)
{
    tm_stroke_id_t id;
    if (app->doc.drawing) tm_doc_draw_end(&app->doc, &id);
    if (app->doc.change_open) tm_doc_change_end(&app->doc);
    /* during the attract loop the document is an archive, not the session */
    if (app->kiosk.attract) return;
    if (app->doc.changes != app->save.saved_changes) app_save_now(app);
}

/* "Save": the animation goes to the export folder from a child process,
 * so the codecs' allocations never touch the station's own heap. */
void app_export_begin(tm_app_t *app)
{
    char err[512];
    tm_export_opts_t o = { app->cfg.export_folder, TM_EXPORT_ALL,
                           app->cfg.export_size ? app->cfg.export_size : 600, (long long)time(NULL), NULL };
    if (tm_export_start(&app->export.job, &app->doc, &o, err, sizeof err) != 0) {
        tm_app_say(app, err);
        return;
    }
    app->export.running = 1;
    tm_app_say(app, "Saving your animation\xe2\x80\xa6");
}

void app_export_check(tm_app_t *app)
{
    if (!app->export.running || !tm_export_poll(&app->export.job)) return;
    app->export.running = 0;
    char msg[900];
    if (app->export.job.ok) app_export_saved(app, app->export.job.result, msg, sizeof msg);
    else snprintf(msg, sizeof msg, "%s", app->export.job.result);
    tm_app_say(app, msg);
}
