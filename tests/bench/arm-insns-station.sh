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
count() { "$TOOL" "$@" | sed -n 's/^guest_insns //p'; }
per() { # program op N M
  a=$(count "$1" --only "$2" --reps "$3"); b=$(count "$1" --only "$2" --reps "$4")
  echo $(( (a - b) / ($3 - $4) ))
}
R=$ARM_BUILD/bench/bench_render
echo "== aarch64 instructions per operation (200-stroke drawing, onion skin on)"
printf '  %-46s %12s\n' "pen move with ink, 1280x800 (event to dirty rects)" "$(per "$R" move 400 100)"
printf '  %-46s %12s\n' "full redraw, 1280x800" "$(per "$R" full 6 2)"
printf '  %-46s %12s\n' "full redraw, 1920x1080" "$(per "$R" full1080 6 2)"
printf '  %-46s %12s\n' "playback: next frame shown, 1280x800" "$(per "$R" play 12 4)"
M=$ARM_BUILD/bench/bench_moving_hint
# on the clips-only database of the whole shared library when it is built
# (make eval-visitor / make bench), else on bench_moving_hint's own clips
LIB=${MOVING_BENCH_DB:-${BUILD:-build}/eval/library.tmdb}
if [ -f "$LIB" ]; then set -- --db "$LIB"; echo "  (moving hint on $LIB, the match within walk)"; else set --
  echo "  (moving hint on bench_moving_hint's own clips: $LIB is not built)"; fi
a=$(count "$M" "$@" --reps 25); b=$(count "$M" "$@" --reps 5)
printf '  %-46s %12s\n' "moving hint: match + next + deform 500 strokes" "$(( (a - b) / 20 ))"
a=$(count "$M" "$@" --prev --reps 25); b=$(count "$M" "$@" --prev --reps 5)
printf '  %-46s %12s\n' "  the same, matched with the previous frame" "$(( (a - b) / 20 ))"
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
printf '  %-46s %12s\n' "Guess skeleton, median of 240 visitor figures" "$median"
printf '  %-46s %12s  (figure %s)\n' "Guess skeleton, largest" "${worst%%:*}" "${worst#*:}"
printf '  %-46s %12s  (%s)\n' "Guess skeleton, largest slice (one a frame)" "$max_slice" "$max_at"
