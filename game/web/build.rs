//! Bundles the files the simulation reads (`assets/skeleton`, `bodies` and
//! `machines`, those the replays' asset hash covers) into the module: writes
//! `$OUT_DIR/bundle.rs`, a list of `("assets/REL", include_bytes!(ABS))`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The folders of `assets/` bundled.
const FOLDERS: [&str; 3] = ["skeleton", "bodies", "machines"];

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a folder entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let assets = manifest.join("../../assets");
    let mut files = Vec::new();
    for folder in FOLDERS {
        let dir = assets.join(folder);
        // Cargo scans a folder named here whole: a file changed, added or
        // removed anywhere under it rebuilds.
        println!("cargo:rerun-if-changed={}", dir.display());
        walk(&dir, &mut files);
    }
    let mut code = String::from(
        "/// The bundled files: path under the assets' parent, bytes.\npub static FILES: &[(&str, &[u8])] = &[\n",
    );
    for f in &files {
        let rel = f
            .strip_prefix(&assets)
            .expect("under assets")
            .to_string_lossy()
            .replace('\\', "/");
        let abs = f.canonicalize().expect("a file");
        writeln!(
            code,
            "    ({:?}, include_bytes!({:?})),",
            format!("assets/{rel}"),
            abs.display().to_string()
        )
        .expect("a string");
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("bundle.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}
