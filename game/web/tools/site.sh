#!/usr/bin/env bash
# Builds the browser's site into target/web/: index.html, ossos_web.js (the
# glue wasm-bindgen writes) and ossos_web_bg.wasm (the game, its assets
# inside), for any static file server. The README's web line runs it.
#
# The tools are those of the Rust ecosystem's own wasm builds: cargo for
# wasm32-unknown-unknown, then wasm-bindgen-cli at exactly the version of
# the wasm-bindgen crate in Cargo.lock (they must match), installed into
# target/tools/ the first time unless one is on PATH. Not trunk: it needs
# wasm-bindgen-cli anyway, fetches its tools from GitHub, and its current
# release needs a newer rustc than this project's.
set -euo pipefail
cd "$(dirname "$0")/../../.."

rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
if [ -z "$want" ]; then
  echo "site.sh: Cargo.lock names no wasm-bindgen crate (run from the repository)" >&2
  exit 1
fi
bindgen=wasm-bindgen
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $want" ]; then
  bindgen=target/tools/bin/wasm-bindgen
  if [ "$("$bindgen" --version 2>/dev/null)" != "wasm-bindgen $want" ]; then
    echo "site.sh: installing wasm-bindgen-cli $want into target/tools (once)" >&2
    # Not --locked: its lock pins a webpki-roots release some registries
    # no longer serve; without default features it needs none of that.
    cargo install --quiet wasm-bindgen-cli --version "=$want" --no-default-features --root target/tools
  fi
fi

cargo build -p web --release --target wasm32-unknown-unknown --target-dir target/web-build
rm -rf target/web
"$bindgen" --target web --no-typescript --out-dir target/web \
  target/web-build/wasm32-unknown-unknown/release/ossos_web.wasm
cp game/web/page/index.html target/web/
