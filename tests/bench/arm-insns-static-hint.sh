#!/bin/sh
# arm-insns-static-hint.sh — aarch64 guest instruction counts of the static
# hint operations, from ../shared/tools/arm-insns:
# cost(op) = (count(op, N) − count(op, M)) / (N − M), which removes start-up
# (opening and checking the database, tm_static_hint_init, making the query): that
# start-up is printed too, so one can see what the differences are taken of.
#   usage: tests/bench/arm-insns-static-hint.sh [[--query-db Q] DB]...
# --query-db Q: the query drawing of the databases named after it is Q's
# middle image (bench_static_hint --query-db), e.g. the 3,000-figure one for
# both the 3,000 and the 30,000-figure databases.
# Prints: after one typical stroke the matching alone (edges, describe,
# votes, ranking) and the whole hint; a full query from scratch; alignment
# plus blending; the worst single slice of a full query and of the update
# after a stroke.  tests/bench/static-hint-summary.sh reads this output.
# Builds $ARM_BUILD/bench/bench_static_hint with the cross compiler
# (ARM_BUILD defaults to $BUILD/arm64-bench, BUILD to build). Without DB it
# uses the bench's own default (build/default.tmdb or a synthetic
# 600-figure database).
set -eu
cd "$(dirname "$0")/../.."
ARM_BUILD=${ARM_BUILD:-${BUILD:-build}/arm64-bench}
TOOL=${ARM_INSNS:-../shared/tools/arm-insns/arm-insns}
[ -x "$TOOL" ] || TOOL=/work/shared/tools/arm-insns/arm-insns
if ! command -v aarch64-linux-gnu-gcc >/dev/null || [ ! -x "$TOOL" ]; then
  echo "arm-insns-static-hint: no aarch64 cross compiler or arm-insns tool; skipped"; exit 0
fi
make --no-print-directory -s CROSS_COMPILE=aarch64-linux-gnu- BUILD="$ARM_BUILD" "$ARM_BUILD/bench/bench_static_hint" >/dev/null
B=$ARM_BUILD/bench/bench_static_hint
count() {
  c=$("$TOOL" "$B" "$@") || { echo "arm-insns-static-hint: $B $* failed" >&2; exit 1; }
  c=$(echo "$c" | sed -n 's/^guest_insns //p')
  case $c in ''|*[!0-9]*) echo "arm-insns-static-hint: no count from $B $*" >&2; exit 1;; esac
  echo "$c"
}
# One count alone first: the tool builds its qemu plugin on first use, and
# two first uses side by side race on it.
count --only setup --reps 1 >/dev/null
# The counts do not depend on the machine's load, so independent runs go
# side by side, $JOBS at a time (default: one per CPU).
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 1)}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
per() { # op N M [args]
  op=$1; n=$2; m=$3; shift 3
  count --only "$op" --reps "$m" "$@" > "$tmp/m" &
  a=$(count --only "$op" --reps "$n" "$@"); wait; b=$(cat "$tmp/m")
  case $b in ''|*[!0-9]*) echo "arm-insns-static-hint: no count for $op" >&2; exit 1;; esac
  echo $(( (a - b) / (n - m) ))
}
# worst single slice of a full query (slice) or of the update after the
# stroke (islice): slice K costs (count(0..K) − count(0..K−1)) / 2 over two
# repetitions.  Prints "worst k n".
worst_slice() { # op [args]
  op=$1; shift
  ns=$(qemu-aarch64 -L "${QEMU_LD_PREFIX:-/}" "$B" --only "${op}s" --reps 1 "$@") || exit 1
  ns=$(echo "$ns" | sed -n "s/^${op}s //p")
  case $ns in ''|*[!0-9]*) echo "arm-insns-static-hint: no slice count for $op" >&2; exit 1;; esac
  k=-1
  while [ "$k" -lt "$ns" ]; do
    j=0
    while [ "$j" -lt "$JOBS" ] && [ "$k" -lt "$ns" ]; do
      count --only "$op" --reps 2 --slice "$k" "$@" > "$tmp/$k" &
      j=$((j + 1)); k=$((k + 1))
    done
    wait
  done
  prev=$(cat "$tmp/-1"); worst=0; wk=0; k=0
  while [ "$k" -lt "$ns" ]; do
    c=$(cat "$tmp/$k")
    case $c$prev in ''|*[!0-9]*) echo "arm-insns-static-hint: no count for slice $k" >&2; exit 1;; esac
    d=$(( (c - prev) / 2 ))
    [ "$d" -gt "$worst" ] && { worst=$d; wk=$k; }
    prev=$c; k=$((k + 1))
  done
  echo "$worst $wk $ns"
}
[ $# -ge 1 ] || set -- ""
query=""
for db in "$@"; do
  if [ "$db" = --query-db ]; then query=next; continue; fi
  if [ "$query" = next ]; then query=$db; continue; fi
  if [ -n "$db" ]; then set -- --db "$db"; label=$db; else set --; label="(bench default db)"; fi
  [ -n "$query" ] && set -- "$@" --query-db "$query"
  echo "== aarch64 instructions per operation, $label${query:+ (query drawn from $query)}"
  # (assigned first, so that a failed count stops the script: set -e)
  v=$(per match 5 1 "$@");       printf '  %-34s %12s\n' "one stroke: matching only" "$v"
  v=$(per incremental 5 1 "$@"); printf '  %-34s %12s\n' "one stroke: whole hint" "$v"
  v=$(per full 3 1 "$@");        printf '  %-34s %12s\n' "full query from scratch" "$v"
  v=$(per align 4 1 "$@");       printf '  %-34s %12s\n' "alignment + blending" "$v"
  v=$(worst_slice slice "$@");   set -- $v "$@"
  printf '  %-34s %12s (slice %d of %d, full query)\n' "worst single slice" "$1" "$2" "$3"
  shift 3
  v=$(worst_slice islice "$@");  set -- $v "$@"
  printf '  %-34s %12s (slice %d of %d, update after the stroke)\n' "worst single slice" "$1" "$2" "$3"
  shift 3
  v=$(count --only setup --reps 1 "$@")
  printf '  %-34s %12s (not in the figures above)\n' "start-up: open db, init, query" "$v"
done
