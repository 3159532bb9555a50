#!/bin/sh
# arm-insns-static-hint.sh — aarch64 guest instruction counts of the static
# hint operations (issue 4 part 7), from ../shared/tools/arm-insns:
# cost(op) = (count(op, N) − count(op, M)) / (N − M), which removes start-up.
#   usage: tests/bench/arm-insns-static-hint.sh [DB]...
# Prints: after one typical stroke the matching alone (edges, describe,
# votes, ranking) and the whole hint; a full query from scratch; alignment
# plus blending; the worst single slice of a full query.
# Builds build/arm64-bench/bench/bench_static_hint with the cross compiler
# (BUILD overridable with ARM_BUILD). Without DB it uses the bench's own
# default (build/default.tmdb or a synthetic 600-figure database).
set -eu
cd "$(dirname "$0")/../.."
ARM_BUILD=${ARM_BUILD:-build/arm64-bench}
TOOL=${ARM_INSNS:-../shared/tools/arm-insns/arm-insns}
[ -x "$TOOL" ] || TOOL=/work/shared/tools/arm-insns/arm-insns
if ! command -v aarch64-linux-gnu-gcc >/dev/null || [ ! -x "$TOOL" ]; then
  echo "arm-insns-static-hint: no aarch64 cross compiler or arm-insns tool; skipped"; exit 0
fi
make --no-print-directory -s CROSS_COMPILE=aarch64-linux-gnu- BUILD="$ARM_BUILD" "$ARM_BUILD/bench/bench_static_hint" >/dev/null
B=$ARM_BUILD/bench/bench_static_hint
count() { "$TOOL" "$B" "$@" | sed -n 's/^guest_insns //p'; }
per() { # op N M [args]
  op=$1; n=$2; m=$3; shift 3
  a=$(count --only "$op" --reps "$n" "$@"); b=$(count --only "$op" --reps "$m" "$@")
  echo $(( (a - b) / (n - m) ))
}
[ $# -ge 1 ] || set -- ""
for db in "$@"; do
  if [ -n "$db" ]; then set -- --db "$db"; label=$db; else set --; label="(bench default db)"; fi
  echo "== aarch64 instructions per operation, $label"
  printf '  %-34s %12s\n' "one stroke: matching only" "$(per match 5 1 "$@")"
  printf '  %-34s %12s\n' "one stroke: whole hint" "$(per incremental 5 1 "$@")"
  printf '  %-34s %12s\n' "full query from scratch" "$(per full 3 1 "$@")"
  printf '  %-34s %12s\n' "alignment + blending" "$(per align 4 1 "$@")"
  ns=$(qemu-aarch64 -L "${QEMU_LD_PREFIX:-/}" "$B" --only slices --reps 1 "$@" | sed -n 's/^slices //p')
  prev=$(count --only slice --reps 2 --slice -1 "$@"); worst=0; wk=0; k=0
  while [ "$k" -lt "$ns" ]; do
    c=$(count --only slice --reps 2 --slice "$k" "$@"); d=$(( (c - prev) / 2 ))
    [ "$d" -gt "$worst" ] && { worst=$d; wk=$k; }
    prev=$c; k=$((k + 1))
  done
  printf '  %-34s %12s (slice %d of %d, full query)\n' "worst single slice" "$worst" "$wk" "$ns"
done
