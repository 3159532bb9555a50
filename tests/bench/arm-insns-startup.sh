#!/bin/sh
# arm-insns-startup.sh — aarch64 guest instruction counts of the station's
# start-up with a hint database, from ../shared/tools/arm-insns:
#   start-up to the first frame: the whole tracemove program (headless
#     display, no pens, no session, no settings file) from exec until it
#     has shown its first frame (--exit-after 0: one pass of the loop, so
#     one idle slice of the database checks is in it, then it exits);
#   the idle slices until the static hint is available (bench_startup
#     --only slices), their instructions in all, count(ticks N) −
#     count(ticks 0), and per slice, count(K) − count(K − 1), for the first
#     two slices of every kind of checking job and one in its middle: the
#     worst of those is printed (within a job every slice does the same
#     work, and the sketch tables' jobs are alike).
#   usage: tests/bench/arm-insns-startup.sh DB...
# Builds into $ARM_BUILD (default $BUILD/arm64-bench) and, for the program
# with the headless display, $ARM_BUILD-headless.
set -eu
cd "$(dirname "$0")/../.."
ARM_BUILD=${ARM_BUILD:-${BUILD:-build}/arm64-bench}
TOOL=${ARM_INSNS:-../shared/tools/arm-insns/arm-insns}
[ -x "$TOOL" ] || TOOL=/work/shared/tools/arm-insns/arm-insns
if ! command -v aarch64-linux-gnu-gcc >/dev/null || [ ! -x "$TOOL" ]; then
  echo "arm-insns-startup: no aarch64 cross compiler or arm-insns tool; skipped"; exit 0
fi
make --no-print-directory -s CROSS_COMPILE=aarch64-linux-gnu- BUILD="$ARM_BUILD" "$ARM_BUILD/bench/bench_startup" >/dev/null
make --no-print-directory -s CROSS_COMPILE=aarch64-linux-gnu- PLATFORM=headless BUILD="$ARM_BUILD-headless" \
  "$ARM_BUILD-headless/tracemove" >/dev/null
B=$ARM_BUILD/bench/bench_startup
P=$ARM_BUILD-headless/tracemove
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 1)}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {
  c=$("$TOOL" "$@" 2>/dev/null | sed -n 's/^guest_insns //p')
  case $c in ''|*[!0-9]*) echo "arm-insns-startup: no count from $*" >&2; exit 1;; esac
  echo "$c"
}
station() { # db: the program to its first frame
  count "$P" --exit-after 0 --no-evdev --no-kiosk --config /dev/null --session "$tmp/none.tmsn" --db "$1"
}
"$TOOL" "$B" --only ticks --ticks -1 >/dev/null 2>&1 || true   # builds the plugin once, alone
echo "== aarch64 instructions, the station's start-up (tracemove, headless display)"
printf '  %-52s %12s\n' "start-up to the first frame, no database" "$(station /nonexistent.tmdb)"
# The counts are taken on a warm page cache: a step checksums only what
# the kernel has read (hintdb_verify.c), so on a cold one they would follow
# the storage's timing.  Cold storage is bench_startup --cold's.
for db in "$@"; do [ -f "$db" ] && cat "$db" > /dev/null; done
for db in "$@"; do
  [ -f "$db" ] || { echo "  $db: missing, skipped"; continue; }
  printf '  %-52s %12s\n' "start-up to the first frame, $db" "$(station "$db")"
done
for db in "$@"; do
  [ -f "$db" ] || continue
  echo "== aarch64 instructions, the idle checks of $db until the static hint is on"
  qemu-aarch64 -L "${QEMU_LD_PREFIX:-/}" "$B" --only slices --db "$db" > "$tmp/map"
  n=$(sed -n 's/^slices //p' "$tmp/map")
  case $n in ''|*[!0-9]*) echo "arm-insns-startup: no slice count for $db" >&2; exit 1;; esac
  # the slices to cost: the first two and the middle one of every kind of
  # job (the small sections, the clips, the images, the first and the last
  # sketch table alike, the patch sketches: jobs 0-3 and the last two)
  awk '/^slicemap/ { k = $2; j = $3; if (!(j in first)) first[j] = k; last[j] = k; if (j > top) top = j }
       END { for (j in first) if (j <= 3 || j >= top - 1) {
               print first[j] - 1; print first[j]; print first[j] + 1; print int((first[j] + last[j]) / 2) } }' "$tmp/map" |
    awk -v n="$n" '$1 >= 1 && $1 < n' | sort -n -u > "$tmp/ks"
  # and the last two: the last checks, the static hint's engine starting
  { echo $((n - 2)); echo $((n - 1)); } >> "$tmp/ks"
  sort -n -u -o "$tmp/ks" "$tmp/ks"
  { echo 0; cat "$tmp/ks"; awk '{ print $1 - 1 }' "$tmp/ks"; echo $((n - 1)); } | sort -n -u > "$tmp/all"
  set -- $(cat "$tmp/all") "--" "$@"
  while [ "$1" != "--" ]; do
    j=0
    while [ "$j" -lt "$JOBS" ] && [ "$1" != "--" ]; do
      count "$B" --only ticks --ticks "$1" --db "$db" > "$tmp/c$1" &
      j=$((j + 1)); shift
    done
    wait
  done
  shift
  worst=0; wk=0
  for k in $(cat "$tmp/ks"); do
    d=$(( $(cat "$tmp/c$k") - $(cat "$tmp/c$((k - 1))") ))
    [ "$d" -gt "$worst" ] && { worst=$d; wk=$k; }
  done
  total=$(( $(cat "$tmp/c$((n - 1))") - $(cat "$tmp/c0") ))
  printf '  %-52s %12s\n' "idle slices until the static hint is on" "$n"
  printf '  %-52s %12s\n' "their instructions in all" "$total"
  printf '  %-52s %12s (slice %d of %d; %d slices sampled)\n' "worst slice sampled" "$worst" "$((wk + 1))" "$n" \
    "$(wc -l < "$tmp/ks")"
  printf '  %-52s %12s\n' "mean slice" "$((total / n))"
done
