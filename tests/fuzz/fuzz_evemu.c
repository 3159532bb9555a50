/* fuzz_evemu.c — libFuzzer target for the evemu replay loader
 * (platform/replay/input_replay.c) and the pen decoder behind it.
 *
 * The bytes are written to a memfd (a tmpfile where memfd is missing) and
 * opened as a recording, exactly as `tracemove --replay FILE` would; a
 * recording that loads is then played to its end.  Invariants checked
 * (abort on violation, so the fuzzer reports them): a refused input has a
 * one-line message; every event played lies inside the screen with
 * pressure in 0..1.
 *
 * Builds with clang -fsanitize=fuzzer,address, or with tests/fuzz/
 * replay_main.c as a plain program over a corpus (tests/fuzz/corpus/evemu,
 * the .evemu files in tests/data).  libevemu prints its own diagnostics on stderr. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "replay/input_replay.h"

static FILE *bytes_to_stream(const uint8_t *data, size_t size)
{
    FILE *fp = NULL;
    int fd = memfd_create("fuzz-evemu", MFD_CLOEXEC);
    if (fd >= 0) {
        fp = fdopen(fd, "w+b");
        if (!fp) close(fd);
    }
    if (!fp) fp = tmpfile();
    if (!fp) return NULL;
    if (size && fwrite(data, 1, size, fp) != size) {
        fclose(fp);
        return NULL;
    }
    rewind(fp);
    return fp;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *fp = bytes_to_stream(data, size);
    if (!fp) return 0;
    tm_pen_map_t map;
    tm_pen_map_default(&map, 640, 480);
    /* let the input choose a rotation too, so every mapping path runs */
    map.rotation = size ? (data[size - 1] % 4) * 90 : 0;
    tm_replay_t *r = NULL;
    char err[512] = "";
    if (tm_replay_open_stream(&r, fp, "fuzz-input", &map, err, sizeof err) != 0) {
        if (err[0] == '\0' || strchr(err, '\n')) abort();
        fclose(fp);
        return 0;
    }
    tm_event_t evs[16];
    /* all at once: every event is due at the largest time */
    for (int guard = 0; !tm_replay_done(r) && guard < 10000000; guard++) {
        int n = tm_replay_poll(r, guard == 0 ? 0 : UINT32_MAX, evs, 16);
        for (int i = 0; i < n; i++) {
            const tm_event_t *e = &evs[i];
            if (e->type == TM_EV_DEVICE) continue;
            if (!(e->x >= 0.0f && e->x <= 639.0f && e->y >= 0.0f && e->y <= 479.0f)) abort();
            if (!(e->pressure >= 0.0f && e->pressure <= 1.0f)) abort();
        }
    }
    tm_replay_close(r);
    fclose(fp);
    return 0;
}
