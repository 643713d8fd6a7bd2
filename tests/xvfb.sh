#!/usr/bin/env bash
# Runs a command under a virtual X server of its own (Xvfb, 1280x720x24),
# with DISPLAY set, and stops the server after it; the command's status is
# the script's. Xvfb itself picks a free display and writes its number when
# it is ready (-displayfd): xvfb-run's way, waiting for a signal that can
# come before it waits, can hang for ever.
set -u
dir=$(mktemp -d)
Xvfb -displayfd 3 -screen 0 1280x720x24 -nolisten tcp 3>"$dir/display" 2>"$dir/xvfb.log" &
xvfb=$!
trap 'kill $xvfb 2>/dev/null; wait $xvfb 2>/dev/null; rm -rf "$dir"' EXIT
for _ in $(seq 200); do
  [ -s "$dir/display" ] && break
  kill -0 $xvfb 2>/dev/null || break
  sleep 0.1
done
if ! [ -s "$dir/display" ]; then
  echo "xvfb.sh: Xvfb did not start within 20 s:" >&2
  cat "$dir/xvfb.log" >&2
  exit 125
fi
DISPLAY=:$(head -1 "$dir/display") "$@"
