#!/bin/sh
# arm-insns-station.sh — aarch64 guest instruction counts of the station's
# per-frame paths, of the moving hint and of Guess skeleton, from
# ../shared/tools/arm-insns:
#   cost(op) = (count(op, N) − count(op, M)) / (N − M)   (start-up removed)
# Guess skeleton runs in slices, one per frame: for every one of the 240
# visitor figures, slice s costs count(--upto s) − count(--upto s−1) (its
# tm_guess_begin counted with slice 1) and the guess count(all) −
# count(--reps 0); printed: the median and largest total, the largest
# slice.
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
  "$ARM_BUILD/bench/bench_render" "$ARM_BUILD/bench/bench_moving_hint" "$ARM_BUILD/bench/bench_guess" >/dev/null
# a program that fails, or a count that is not a number, stops the script
# with the program's message (no made-up difference of two empty counts)
count() {
  out=$("$TOOL" "$@" 2>&1) || { echo "arm-insns-station: $* failed: $out" >&2; exit 1; }
  c=$(echo "$out" | sed -n 's/^guest_insns //p')
  case $c in ''|*[!0-9]*) echo "arm-insns-station: no count from $*: $out" >&2; exit 1;; esac
  echo "$c"
}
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
# right after a load: the tap's frame draws the new frame's ink; its onion
# neighbours and thumbnails come in the idle frames after it
row "frame jump 3 on, right after a load (no idle frame), 1280x800" "$(per "$R" jumpcold 6 2)" "8 M"
row "frame jump 3 on, right after a load (no idle frame), 1920x1080" "$(per "$R" jumpcold1080 6 2)" "14 M"
row "  the same, tap + 4 idle frames (onion skins drawn; all 5)" "$(per "$R" jumpcoldidle 6 2)" ""
row "undo/redo of a stroke across the canvas, 1280x800 (tap frame)" "$(per "$R" undo 6 2)" "8 M"
row "undo/redo across the canvas, tap + 4 idle frames (all 5)" "$(per "$R" undoidle 6 2)" ""
row "undo/redo of an ordinary stroke, 1280x800 (tap frame)" "$(per "$R" undosmall 6 2)" "8 M"
row "mode change (onion skins off/on), 1280x800" "$(per "$R" onion 6 2)" "8 M"
row "playback: next frame shown, frames kept (per 12 fps step)" "$(per "$R" play 12 4)" "6 M"
row "playback: 24 frames, next prepared in idle (per step, all 5)" "$(per "$R" play24 12 4)" ""
row "idle display frame while the store fills after a load (mean)" "$(per "$R" fill 120 40)" ""
row "whole screen from nothing, new document, 1280x800" "$(per "$R" fullnew 4 2)" "8 M"
row "whole screen from nothing, new document, 1920x1080" "$(per "$R" fullnew1080 4 2)" "14 M"
# a document replaced by one with a 200-stroke frame (a load, a resize):
# that frame's ink is drawn from its strokes in the one display frame
row "whole screen, a 200-stroke frame loaded/resized, 1280x800" "$(per "$R" full 4 2)" ""
row "whole screen, a 200-stroke frame loaded/resized, 1920x1080" "$(per "$R" full1080 4 2)" ""
M=$ARM_BUILD/bench/bench_moving_hint
# on the clips-only database of the whole shared library when it is built
# (make eval-visitor / make bench), else on bench_moving_hint's own clips
LIB=${MOVING_BENCH_DB:-${BUILD:-build}/eval/library.tmdb}
if [ -f "$LIB" ]; then set -- --db "$LIB"; echo "  (moving hint on $LIB, the match within walk)"; else set --
  echo "  (moving hint on bench_moving_hint's own clips: $LIB is not built)"; fi
a=$(count "$M" "$@" --reps 25); b=$(count "$M" "$@" --reps 5)
row "moving hint: match + next + deform 500 strokes" "$(( (a - b) / 20 ))" "3 M"
a=$(count "$M" "$@" --prev --reps 25); b=$(count "$M" "$@" --prev --reps 5)
row "  the same, matched with the previous frame" "$(( (a - b) / 20 ))" "3 M"
G=$ARM_BUILD/bench/bench_guess
totals=""; max_slice=0; max_at=""; k=0
while [ $k -lt 240 ]; do
  base=$(count "$G" --fig $k --reps 0)
  out=$("$TOOL" "$G" --fig $k --reps 1)
  n=$(echo "$out" | sed -n 's/^figure [0-9]*: \([0-9]*\) slices.*/\1/p')
  all=$(echo "$out" | sed -n 's/^guest_insns //p')
  prev=$base; s=1
  while [ $s -le "$n" ]; do
    if [ $s -eq "$n" ]; then c=$all; else c=$(count "$G" --fig $k --reps 1 --upto $s); fi
    if [ $((c - prev)) -gt $max_slice ]; then max_slice=$((c - prev)); max_at="figure $k, slice $s of $n"; fi
    prev=$c; s=$((s + 1))
  done
  totals="$totals $((all - base)):$k"
  k=$((k + 1))
done
sorted=$(echo $totals | tr ' ' '\n' | sort -t: -k1,1n)
median=$(echo "$sorted" | sed -n '120p' | cut -d: -f1)
worst=$(echo "$sorted" | tail -1)
row "Guess skeleton, median of 240 visitor figures" "$median" ""
printf '  %-46s %12s  (figure %s)\n' "Guess skeleton, largest" "${worst%%:*}" "${worst#*:}"
printf '  %-46s %12s  (%s)\n' "Guess skeleton, largest slice (one a frame)" "$max_slice" "$max_at"
