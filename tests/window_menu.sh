#!/usr/bin/env bash
# The window's menu, cover and quit keys, driven as a player would (run by
# tests/window.rs under tests/xvfb.sh, with OSSOS the game's binary, LOG
# its log file, LIBRARY a library imported from the BVH clip BVH, MAP its
# name map onto the biped; needs
# xdotool and openbox). Then the viewer's keys, on LIBRARY. Prints a "step ..." line before each step,
# and the "cpu covered N", "status N" lines that the test reads. Every wait
# is bounded: a step that fails says so and ends the script (status 1).
set -u
# Whatever happens, no game is left running.
trap 'kill $(jobs -p) 2>/dev/null' EXIT
fail() { echo "failed: $*"; exit 1; }
step() { echo "step $*"; }
from=1
mark() { from=$(($(wc -l <"$LOG") + 1)); } # later waits read the log from here
wait_for() { # a line in the log since the last mark, for up to 30 s
  for _ in $(seq 300); do tail -n +"$from" "$LOG" | grep -q "$1" && return 0; sleep 0.1; done
  fail "no '$1' in the log within 30 s"
}
window() { # the window named $1, once it exists (30 s at most)
  timeout 30 xdotool search --sync --name "^$1\$" | head -1
}
alive() { # the game $1 still runs (not ended, not a zombie)
  [ -r "/proc/$1/stat" ] && [ "$(awk '{ print $3 }' "/proc/$1/stat")" != Z ] ||
    fail "the game ($1) is gone"
}
cpu() { awk '{ print $14 + $15 }' "/proc/$1/stat"; } # clock ticks used by $1
key() {
  step "key $*"
  mark
  timeout 10 xdotool windowfocus --sync "$wid" || fail "could not focus the window"
  xdotool key "$@" || fail "xdotool key $*"
  sleep 0.4
}
ended() { # the status of game $1, which must end within 30 s
  for _ in $(seq 300); do
    if ! kill -0 "$1" 2>/dev/null; then
      wait "$1"; echo "status $?"; return
    fi
    sleep 0.1
  done
  fail "the game did not end within 30 s"
}

step "play"
"$OSSOS" play >>"$LOG" 2>&1 &
game=$!
wid=$(window Ossos)
[ -n "$wid" ] || fail "no window named Ossos within 30 s"
wait_for "first frame presented"
sleep 1
key Escape && wait_for "pause menu opened"
key Escape && wait_for "pause menu closed: resume"
# Another window over it: the game stops drawing and sleeps.
step "cover"
mark
"$OSSOS" play --ticks 1000000 >/dev/null 2>&1 &
cover=$!
wait_for "window hidden (Covered)"
sleep 0.5
alive "$game"; before=$(cpu "$game"); sleep 3; alive "$game"; after=$(cpu "$game")
echo "cpu covered $((after - before)) of 300"
step "uncover"
mark
kill "$cover"; wait "$cover" 2>/dev/null
wait_for "window shown (Covered no more)"
# Minimised by a window manager (openbox, from here on): it sleeps again.
step "minimise"
openbox >/dev/null 2>&1 &
# Until openbox manages the window: it then gives it a desktop.
managed=no
for _ in $(seq 100); do
  xdotool get_desktop_for_window "$wid" >/dev/null 2>&1 && { managed=yes; break; }
  sleep 0.1
done
[ $managed = yes ] || fail "openbox did not manage the window within 10 s"
sleep 0.5
mark
timeout 10 xdotool windowminimize --sync "$wid" || fail "could not minimise the window"
wait_for "window hidden"
sleep 0.5
alive "$game"; before=$(cpu "$game"); sleep 3; alive "$game"; after=$(cpu "$game")
echo "cpu minimised $((after - before)) of 300"
step "restore"
mark
timeout 10 xdotool windowactivate --sync "$wid" || fail "could not restore the window"
wait_for "window shown"
key Escape && wait_for "pause menu opened"
key Down
key Return
ended "$game"

# Ctrl+Q, from play.
step "play again"
mark
"$OSSOS" play >>"$LOG" 2>&1 &
game=$!
wid=$(window Ossos)
[ -n "$wid" ] || fail "no window named Ossos within 30 s"
wait_for "first frame presented"
sleep 1
key ctrl+q
ended "$game"

# The viewer: pause, a frame on, the next key, quit.
step "view"
mark
"$OSSOS" view "$LIBRARY" --bvh "$BVH" --map "$MAP" >>"$LOG" 2>&1 &
game=$!
wid=$(window "Ossos view")
[ -n "$wid" ] || fail "no window named Ossos view within 30 s"
wait_for "view: first frame presented"
sleep 1
key space && wait_for "view paused at frame"
key Right && wait_for "view stepped to frame"
key Next && wait_for "view went to the key at frame"
key Escape && wait_for "view closed"
ended "$game"
