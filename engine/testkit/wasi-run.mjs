#!/usr/bin/env node
// Runs a wasm32-wasip1 program (a cargo test binary too) under Node's WASI:
// the runner of .cargo/config.toml for that target, so that
// `cargo test --target wasm32-wasip1` runs  wasi-run.mjs NAME-HASH.wasm [test args...]
// The workspace root (nearest ancestor of the cwd holding Cargo.lock, or
// $WASI_ROOT) is preopened at the same path, so absolute paths such as
// env!("CARGO_MANIFEST_DIR").join("../assets") resolve; the guest's cwd is "/".
import { readFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { WASI } from 'node:wasi';
import process from 'node:process';

const [wasmPath, ...args] = process.argv.slice(2);
if (!wasmPath) { console.error('usage: wasi-run.mjs FILE.wasm [ARGS...]'); process.exit(2); }
let root = process.env.WASI_ROOT ? resolve(process.env.WASI_ROOT) : process.cwd();
if (!process.env.WASI_ROOT) {
  for (let d = root; ; d = dirname(d)) {
    if (existsSync(join(d, 'Cargo.lock'))) { root = d; break; }
    if (dirname(d) === d) break;
  }
}
const wasi = new WASI({
  version: 'preview1',
  args: [wasmPath, ...args],
  env: process.env,
  preopens: { [root]: root },
  returnOnExit: true,
});
const module = await WebAssembly.compile(await readFile(wasmPath));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
process.exitCode = wasi.start(instance); // a panic (panic=abort) throws RuntimeError: unreachable -> exit 1
