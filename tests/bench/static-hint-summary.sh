#!/bin/sh
# static-hint-summary.sh — the static pose hint's figures against its targets
# (design §8), read from the outputs of bench_static_hint
# (x86 medians) and tests/bench/arm-insns-static-hint.sh (aarch64 counts):
#   usage: static-hint-summary.sh X86_OUT ARM_OUT EDGES_DB DB_3K DB_30K
# EDGES_DB may be "" (no ../shared/data).  Every verdict is computed here
# from the two outputs; nothing is a stored figure except the targets:
#   after one typical stroke, matching ≤ 6 M and the whole hint ≤ 30 M
#   aarch64 instructions; no slice over 6 M; the 30k-figure database's full
#   query and one-stroke matching at most 3x the 3k-figure one's; a full
#   query on the shared edge database at least 100x faster (x86 median) than
#   the authors' 1.1–1.9 s (single thread, their 639-figure database, this
#   kind of machine).  Figures, not assertions: it always exits 0 when it
#   could read its inputs.
set -eu
[ $# -eq 5 ] || { echo "usage: $0 X86_OUT ARM_OUT EDGES_DB DB_3K DB_30K" >&2; exit 2; }
exec awk -v edges="$3" -v db3k="$4" -v db30k="$5" '
function mi(x) { return sprintf("%7.2f M", x / 1e6) }
function verdict(ok) { return ok ? "met" : "NOT MET" }
function row(what, a, d, lim) {
  if (!(d in a)) printf "    %-32s no count\n", what
  else printf "    %-32s %s   target <= %2d M   %s\n", what, mi(a[d]), lim / 1e6, verdict(a[d] <= lim)
}
{ file = FILENAME == ARGV[1] ? 1 : 2 }
# bench_static_hint: "PATH: N images, ..." then "  full query from scratch  X ms"
file == 1 && /^[^ ].*: [0-9]+ images,/ {
  cur = $0; sub(/: [0-9]+ images,.*/, "", cur)
  n = $0; sub(/^.*: /, "", n); sub(/ images,.*/, "", n); figs[cur] = n + 0
  x86db[++nx86] = cur
}
file == 1 && /^load average / { load = $0 }
file == 1 && /^  full query from scratch/ { for (i = 1; i <= NF; i++) if ($(i + 1) == "ms") xfull[cur] = $i + 0 }
# arm-insns-static-hint.sh: "== aarch64 instructions per operation, PATH[ (query drawn from Q)]"
file == 2 && /^arm-insns-static-hint: .*skipped/ { armskip = $0 }
file == 2 && /^== aarch64 instructions per operation, / {
  cur = $0; sub(/^== aarch64 instructions per operation, /, "", cur); sub(/ \(query drawn from .*\)$/, "", cur)
  armdb[++narm] = cur
}
file == 2 && /^  one stroke: matching only/ { match_[cur] = $NF + 0 }
file == 2 && /^  one stroke: whole hint/     { hint[cur] = $NF + 0 }
file == 2 && /^  full query from scratch/    { full[cur] = $NF + 0 }
file == 2 && /^  alignment \+ blending/      { align[cur] = $NF + 0 }
file == 2 && /^  worst single slice/ {
  v = $4 + 0; if (!(cur in slice) || v > slice[cur]) { slice[cur] = v; slicewhere[cur] = $0; sub(/^[^(]*\(/, "", slicewhere[cur]); sub(/\)$/, "", slicewhere[cur]) }
}
file == 2 && /^  start-up: / { s = $0; sub(/^[^0-9]*/, "", s); setup[cur] = s + 0 }
END {
  print "== static pose hint: the figures above against the targets (design §8)"
  if (armskip != "" || narm == 0) print "  aarch64 counts: none (" (armskip != "" ? armskip : "no output") ")"
  for (i = 1; i <= narm; i++) {
    d = armdb[i]
    printf "  %s (%s figures), aarch64 guest instructions:\n", d, (d in figs) ? figs[d] : "?"
    row("one stroke: matching only", match_, d, 6e6)
    row("one stroke: whole hint", hint, d, 30e6)
    row("worst single slice", slice, d, 6e6)
    printf "      (the worst is %s)\n", slicewhere[d]
    printf "    %-32s %s   (no target of its own)\n", "full query from scratch", mi(full[d])
    printf "    %-32s %s   (part of the whole hint)\n", "alignment + blending", mi(align[d])
    if ((d in setup) && full[d] > 0)
      printf "    %-32s %s   (%.0fx a full query; subtracted, not in the figures)\n", "start-up: open db, init, query", mi(setup[d]), setup[d] / full[d]
  }
  if ((db3k in full) && (db30k in full) && (db3k in match_) && (db30k in match_) && full[db3k] > 0 && match_[db3k] > 0) {
    printf "  scaling, %s (%s figures) over %s (%s figures), same query, %.1fx the figures:\n", db30k, figs[db30k], db3k, figs[db3k], (figs[db3k] > 0 ? figs[db30k] / figs[db3k] : 0)
    r = full[db30k] / full[db3k]
    printf "    %-32s %7.2fx     target <= 3x      %s\n", "full query", r, verdict(r <= 3)
    r = match_[db30k] / match_[db3k]
    printf "    %-32s %7.2fx     target <= 3x      %s\n", "one stroke: matching only", r, verdict(r <= 3)
    if (hint[db3k] > 0) printf "    %-32s %7.2fx     (no target of its own)\n", "one stroke: whole hint", hint[db30k] / hint[db3k]
  } else print "  scaling 30k/3k: no aarch64 counts for both databases"
  if (edges == "") print "  against the authors: no shared edge database (../shared/data is not here)"
  else if (!(edges in xfull) || xfull[edges] <= 0) print "  against the authors: no x86 full-query median for " edges
  else {
    lo = 1100 / xfull[edges]; hi = 1900 / xfull[edges]
    printf "  against the authors (1.1-1.9 s a full query, single thread, 639 figures, this kind of machine):\n"
    printf "    full query, x86 median on %s (%s figures): %.3f ms = %.0fx to %.0fx faster   target >= 100x   %s\n", edges, figs[edges], xfull[edges], lo, hi, (lo >= 100 ? "met" : (hi >= 100 ? "met against 1.9 s only, NOT MET against 1.1 s" : "NOT MET"))
    if (load != "") printf "      (%s: the medians are thread CPU time, yet other work on the machine still slows them)\n", load
  }
}' "$1" "$2"
