#!/usr/bin/env bash
# The window's menu, cover and quit keys, driven as a player would (run by
# tests/window.rs under xvfb-run, with OSSOS the game's binary and LOG its
# log file; needs xdotool). Prints "cpu covered N", "status N" lines that
# the test reads.
set -u
# Whatever happens, no game is left running.
trap 'kill $(jobs -p) 2>/dev/null' EXIT
wait_for() { # a line in the log, for up to 30 s
  for _ in $(seq 300); do grep -q "$1" "$LOG" && return 0; sleep 0.1; done
  echo "timed out waiting for '$1'"; return 1
}
cpu() { awk '{ print $14 + $15 }' "/proc/$1/stat"; }
key() { xdotool windowfocus --sync "$wid" && xdotool key "$@" && sleep 0.4; }

"$OSSOS" play >>"$LOG" 2>&1 &
game=$!
wid=$(xdotool search --sync --name '^Ossos$' | head -1)
wait_for "first frame presented"
sleep 1
key Escape && wait_for "pause menu opened"
key Escape && wait_for "pause menu closed: resume"
# Another window over it: the game stops drawing and sleeps.
"$OSSOS" play --ticks 1000000 >/dev/null 2>&1 &
cover=$!
wait_for "window hidden (Covered)"
sleep 0.5
before=$(cpu "$game"); sleep 3; after=$(cpu "$game")
echo "cpu covered $((after - before)) of 300"
kill "$cover"; wait "$cover" 2>/dev/null
wait_for "window shown (Covered no more)"
key Escape && wait_for "pause menu opened"
key Down
key Return
wait "$game"; echo "status $?"

# Ctrl+Q, from play.
"$OSSOS" play >>"$LOG" 2>&1 &
game=$!
wid=$(xdotool search --sync --name '^Ossos$' | head -1)
sleep 2
key ctrl+q
wait "$game"; echo "status $?"
