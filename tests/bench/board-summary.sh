#!/bin/sh
# board-summary.sh — the station on the board against its budgets: every
# row of the frame and start-up table (aarch64 guest instructions, ≈ 1 M a
# millisecond on a Cortex-A53 at 1.2 GHz, so a 60 Hz frame is ~10–15 M),
# read from what the bench scripts printed:
#   usage: board-summary.sh STATION_OUT STARTUP_OUT COLD_OUT DEFAULT_DB DB_3K DB_30K
# STATION_OUT: tests/bench/arm-insns-station.sh (pen move, frame changes,
# jumps, undo, mode change, whole screen, playback); STARTUP_OUT: tests/bench/arm-insns-startup.sh (start-up to the
# first frame, the idle checks until the static hint is on); COLD_OUT:
# bench_startup --cold (x86: the cold first query's major page faults and
# the image counts).  The database size a figure is the file's size over
# its images.  Nothing is a stored figure except the budgets; a missing
# input gives "no figure".  Figures, not assertions: exits 0.
set -eu
[ $# -eq 6 ] || { echo "usage: $0 STATION_OUT STARTUP_OUT COLD_OUT DEFAULT_DB DB_3K DB_30K" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# a missing output reads as an empty one (its rows: no figure)
for i in 1 2 3; do eval "f=\${$i}"; if [ -f "$f" ]; then cp "$f" "$tmp/in$i"; else : > "$tmp/in$i"; fi; done
size() { [ -f "$1" ] && stat -L -c %s "$1" || echo 0; }
awk -v dflt="$4" -v db3k="$5" -v db30k="$6" -v sdflt="$(size "$4")" -v s3k="$(size "$5")" \
  -v s30k="$(size "$6")" '
function fig(v, unit) {
  if (v == "") return "no figure"
  if (unit == "KB") return sprintf("%.2f KB", v / 1024)
  if (unit == "n") return sprintf("%d", v)
  if (v >= 1e6) return sprintf("%.1f M", v / 1e6)
  return sprintf("%.1f k", v / 1e3)
}
function row(what, v, unit, lim, limtext) {
  printf "  %-50s %12s   %-22s %s\n", what, fig(v, unit), limtext,
         v == "" ? "" : (lim == "" ? "" : (v + 0 <= lim ? "met" : "NOT MET"))
}
{ file = FILENAME == ARGV[1] ? 1 : FILENAME == ARGV[2] ? 2 : 3 }
# arm-insns-station.sh rows: a 62-column label, the figure in columns 66-77
function stv() { v = substr($0, 66, 12); gsub(/ /, "", v); return v == "" ? "" : v + 0 }
file == 1 && /^  pen move with ink, 1280x800/                  { pen = stv() }
file == 1 && /^  frame change, layers kept, 1280x800/          { frame800 = stv() }
file == 1 && /^  frame change, layers kept, 1920x1080/         { frame1080 = stv() }
file == 1 && /^  frame jump 3 on, 10 s idle .*1280x800/        { jump800 = stv() }
file == 1 && /^  frame jump 3 on, 10 s idle .*1920x1080/       { jump1080 = stv() }
file == 1 && /^  frame jump 3 on, right after a load .*1280x800/  { cold800 = stv() }
file == 1 && /^  frame jump 3 on, right after a load .*1920x1080/ { cold1080 = stv() }
file == 1 && /^  undo\/redo of a stroke across the canvas/     { undo = stv() }
file == 1 && /^  undo\/redo of an ordinary stroke/             { undosmall = stv() }
file == 1 && /^  mode change/                                  { mode = stv() }
file == 1 && /^  whole screen from nothing, new document, 1280x800/  { whole800 = stv() }
file == 1 && /^  whole screen from nothing, new document, 1920x1080/ { whole1080 = stv() }
file == 1 && /^  whole screen, a 200-stroke frame .*1280x800/  { load800 = stv() }
file == 1 && /^  whole screen, a 200-stroke frame .*1920x1080/ { load1080 = stv() }
file == 1 && /^  playback: next frame shown, frames kept/      { play = stv() }
file == 1 && /^  playback: 24 frames/                          { play24 = stv() }
file == 2 && /^  start-up to the first frame, no database/ { up["none"] = $NF; next }
file == 2 && /^  start-up to the first frame, / {
  d = $0; sub(/^  start-up to the first frame, /, "", d); sub(/ +[0-9]+$/, "", d); up[d] = $NF
}
file == 2 && /^== aarch64 instructions, the idle checks of / {
  cur = $0; sub(/^== aarch64 instructions, the idle checks of /, "", cur); sub(/ until the static hint is on$/, "", cur)
}
file == 2 && /^  idle slices until the static hint is on/ { slices[cur] = $NF }
file == 2 && /^  their instructions in all/               { checks[cur] = $NF }
file == 2 && /^  worst slice sampled/ { s = $0; sub(/^  worst slice sampled +/, "", s); sub(/ .*/, "", s); worst[cur] = s }
file == 2 && /^  mean slice/ { mean[cur] = $NF }
file == 3 && /: the cold first query \(/ {
  cur = $0; sub(/: the cold first query.*/, "", cur)
  n = $0; sub(/^.*\(/, "", n); sub(/ images.*/, "", n); images[cur] = n + 0
}
file == 3 && /^  first query, file.s pages dropped/        { cold[cur] = $(NF - 5) }
file == 3 && /^  first query, after the station.s checking/ { warm[cur] = $(NF - 5) }
END {
  print "== the station on the board: aarch64 instructions against the budgets (~1 M a ms on a Cortex-A53)"
  printf "  %-50s %12s   %-22s %s\n", "operation", "figure", "budget", ""
  row("pen move with ink, 1280x800", pen, "", "", "(fine: no budget)")
  print "  full redraws (the display frame of the tap; with its 4 idle frames for frame changes):"
  row("  frame change, layers kept, 1280x800", frame800, "", 8e6, "<= 8 M")
  row("  frame change, layers kept, 1920x1080", frame1080, "", 14e6, "<= 14 M")
  row("  frame jump 3 on after 10 s idle, 1280x800", jump800, "", 8e6, "<= 8 M")
  row("  frame jump 3 on after 10 s idle, 1920x1080", jump1080, "", 14e6, "<= 14 M")
  row("  frame jump 3 on right after a load, 1280x800", cold800, "", 8e6, "<= 8 M")
  row("  frame jump 3 on right after a load, 1920x1080", cold1080, "", 14e6, "<= 14 M")
  row("  undo/redo of a stroke across the canvas", undo, "", 8e6, "<= 8 M")
  row("  undo/redo of an ordinary stroke", undosmall, "", 8e6, "<= 8 M")
  row("  mode change (onion skins off/on)", mode, "", 8e6, "<= 8 M")
  row("  whole screen, new document, 1280x800", whole800, "", 8e6, "<= 8 M")
  row("  whole screen, new document, 1920x1080", whole1080, "", 14e6, "<= 14 M")
  row("  whole screen, 200-stroke frame loaded/resized", load800, "", "", "(reported: no tap)")
  row("  the same, 1920x1080", load1080, "", "", "(reported: no tap)")
  row("playback, next frame shown (frames kept)", play, "", 6e6, "<= 6 M")
  row("playback, 24 frames (next prepared in idle)", play24, "", 6e6, "<= 6 M")
  row("start-up to the first frame, 30k-figure db", up[db30k], "", 150e6, "<= 150 M")
  row("start-up to the first frame, default db", up[dflt], "", 60e6, "<= 60 M")
  row("start-up to the first frame, 3k-figure db", up[db3k], "", 150e6, "<= 150 M (as at 30k)")
  row("  (the same without a database)", up["none"], "", "", "")
  if ((dflt in images) && images[dflt] > 0) row("database size a figure, default db", sdflt / images[dflt], "KB", 6 * 1024, "<= 6 KB")
  else row("database size a figure, default db", "", "KB", "", "<= 6 KB")
  if ((db30k in images) && images[db30k] > 0) row("database size a figure, 30k-figure db", s30k / images[db30k], "KB", 6 * 1024, "<= 6 KB")
  else row("database size a figure, 30k-figure db", "", "KB", "", "<= 6 KB")
  row("cold first query, major page faults, 30k db", cold[db30k], "n", "", "(reported)")
  row("  after the station'"'"'s checking pass", warm[db30k], "n", 0, "0 (no waits on storage)")
  row("cold first query, major page faults, default db", cold[dflt], "n", "", "(reported)")
  row("  after the station'"'"'s checking pass", warm[dflt], "n", 0, "0 (no waits on storage)")
  print "  after the first frame: the idle checks until the static hint is on (one slice a display frame)"
  split(dflt " " db3k " " db30k, ds, " ")
  for (i = 1; i <= 3; i++) {
    d = ds[i]
    if (!(d in slices)) { printf "    %s: no figure\n", d; continue }
    printf "    %s: %d slices, %s in all, mean %s a slice\n", d, slices[d], fig(checks[d], ""), fig(mean[d], "")
    row("    worst slice sampled", worst[d], "", 4e6, "<= 4 M (fits a frame)")
  }
}' "$tmp/in1" "$tmp/in2" "$tmp/in3"
