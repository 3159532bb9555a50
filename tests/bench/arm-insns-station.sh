#!/bin/sh
# arm-insns-station.sh — aarch64 guest instruction counts of the station's
# per-frame paths and of the moving hint, from ../shared/tools/arm-insns:
#   cost(op) = (count(op, N) − count(op, M)) / (N − M)   (start-up removed)
# Builds the benches with the cross compiler into $ARM_BUILD (default
# $BUILD/arm64-bench, BUILD defaulting to build).
set -eu
cd "$(dirname "$0")/../.."
ARM_BUILD=${ARM_BUILD:-${BUILD:-build}/arm64-bench}
TOOL=${ARM_INSNS:-../shared/tools/arm-insns/arm-insns}
if ! command -v aarch64-linux-gnu-gcc >/dev/null || [ ! -x "$TOOL" ]; then
  echo "arm-insns-station: no aarch64 cross compiler or ../shared/tools/arm-insns; skipped"; exit 0
fi
make --no-print-directory -s CROSS_COMPILE=aarch64-linux-gnu- BUILD="$ARM_BUILD" \
  "$ARM_BUILD/bench/bench_render" "$ARM_BUILD/bench/bench_moving_hint" >/dev/null
count() { "$TOOL" "$@" | sed -n 's/^guest_insns //p'; }
per() { # program op N M
  a=$(count "$1" --only "$2" --reps "$3"); b=$(count "$1" --only "$2" --reps "$4")
  echo $(( (a - b) / ($3 - $4) ))
}
R=$ARM_BUILD/bench/bench_render
echo "== aarch64 instructions per operation (onion skins on; budget beside where there is one)"
row() { printf '  %-62s %12s %8s\n' "$1" "$2" "$3"; }
row "pen move with ink, 1280x800 (event to dirty rects)" "$(per "$R" move 400 100)" "~60 k"
# a tap and the four idle display frames after it (12 fps taps at 60 Hz)
row "frame change, layers kept, 1280x800 (tap + 4 idle frames)" "$(per "$R" frame 12 4)" "8 M"
row "frame change, layers kept, 1920x1080" "$(per "$R" frame1080 12 4)" "14 M"
row "frame change, first pass (+ frame two on prepared in idle)" "$(per "$R" framefirst 12 4)" ""
row "frame jump 3 on, 10 s idle after drawing/loading, 1280x800" "$(per "$R" jump 6 2)" "8 M"
row "frame jump 3 on, 10 s idle after drawing/loading, 1920x1080" "$(per "$R" jump1080 6 2)" "14 M"
row "frame jump 3 on, right after a load (no idle frame), 1280x800" "$(per "$R" jumpcold 6 2)" ""
row "frame jump 3 on, right after a load (no idle frame), 1920x1080" "$(per "$R" jumpcold1080 6 2)" ""
row "undo/redo of a stroke across the canvas, 1280x800 (tap frame)" "$(per "$R" undo 6 2)" "8 M"
row "undo/redo across the canvas, tap + 4 idle frames (all 5)" "$(per "$R" undoidle 6 2)" ""
row "undo/redo of an ordinary stroke, 1280x800 (tap frame)" "$(per "$R" undosmall 6 2)" "8 M"
row "mode change (onion skins off/on), 1280x800" "$(per "$R" onion 6 2)" "8 M"
row "playback: next frame shown, frames kept (per 12 fps step)" "$(per "$R" play 12 4)" "6 M"
row "playback: 24 frames, next prepared in idle (per step, all 5)" "$(per "$R" play24 12 4)" ""
row "idle display frame while the store fills after a load (mean)" "$(per "$R" fill 120 40)" ""
row "whole screen from nothing (new document, resize), 1280x800" "$(per "$R" full 4 2)" ""
row "whole screen from nothing, 1920x1080" "$(per "$R" full1080 4 2)" ""
M=$ARM_BUILD/bench/bench_moving_hint
a=$(count "$M" --reps 25); b=$(count "$M" --reps 5)
row "moving hint: match + next + deform 500 strokes" "$(( (a - b) / 20 ))" ""
