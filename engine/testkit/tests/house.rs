//! The house's own rules, checked on the repository as it stands.
//!
//! - No crate has a circle of module uses (`house/modules.rs` says what a
//!   use is), so every module can be read knowing only what it uses.
//! - Every repository path a tracked Markdown file names exists
//!   (`house/docs.rs` says what is taken for a path).
//! - The root `tests/` holds tests of the game crate and of its binary
//!   only; the engine's and the simulation's are theirs.
//! - The simulation builds without the renderer, the window or the
//!   gamepad: nothing it decides can touch the GPU or a device.

#[path = "house/docs.rs"]
mod docs;
#[path = "house/modules.rs"]
mod modules;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// The crates whose modules are checked: each one's root file.
const CRATES: [&str; 5] = [
    "engine/src/lib.rs",
    "game/sim/src/lib.rs",
    "game/src/lib.rs",
    "game/web/src/lib.rs",
    "engine/testkit/src/lib.rs",
];

#[test]
fn no_crate_has_a_circle_of_module_uses() {
    let root = root();
    let mut report = String::new();
    for krate in CRATES {
        let graph = modules::read_crate(&root.join(krate));
        assert!(
            graph.modules.len() > 1 || krate.contains("testkit"),
            "{krate}: modules found"
        );
        for set in modules::circles(&graph) {
            report += &format!("{krate}: {}", modules::describe(&graph, &set, &root));
        }
    }
    assert!(report.is_empty(), "module circles:\n{report}");
}

/// A crate written for the check: the uses it must see, and not see.
#[test]
fn the_circle_check_sees_circles_where_they_are() {
    let dir = std::env::temp_dir().join(format!("house-circles-{}", std::process::id()));
    let write = |name: &str, text: &str| {
        let f = dir.join(name);
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(f, text).unwrap();
    };
    write(
        "lib.rs",
        "pub mod a;\npub mod b;\nmod c;\npub mod d;\npub use d::Thing;\n",
    );
    // a uses b's item through a path; b uses a's through a `use`.
    write(
        "a.rs",
        "pub struct A;\npub fn f() -> crate::b::B { crate::b::B }\n",
    );
    write("b.rs", "use crate::a::A;\npub struct B;\npub fn g(_: A) {}\n");
    // c uses d only through the root's re-export, and its child uses it:
    // neither is a circle, and the child's use of its parent is not a use.
    write(
        "c.rs",
        "mod inner { pub fn h() -> super::super::Thing { super::C; crate::Thing } }\npub struct C;\n",
    );
    write(
        "d.rs",
        "pub struct Thing;\n#[cfg(test)]\nmod tests { use crate::c; fn t() { assert!(matches!(1, 1)); let _ = c::C; } }\n",
    );
    let graph = modules::read_crate(&dir.join("lib.rs"));
    let names: Vec<Vec<String>> = modules::circles(&graph)
        .iter()
        .map(|set| set.iter().map(modules::name).collect())
        .collect();
    assert_eq!(names, [vec!["a".to_owned(), "b".to_owned()]]);
    let used = |from: &str| -> Vec<String> {
        let m: Vec<String> = from
            .split("::")
            .filter(|s| !s.is_empty())
            .map(str::to_owned)
            .collect();
        graph.uses[&m].keys().map(modules::name).collect()
    };
    assert_eq!(
        used("c::inner"),
        ["d"],
        "through the re-export, to where it is defined"
    );
    assert_eq!(used("d::tests"), ["c"]);
    assert!(used("d").is_empty(), "a test module's uses are its own");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The tracked Markdown files (as git lists them; the fuzzers' corpora and
/// build outputs are not tracked).
fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let out = Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
            "*.md",
        ])
        .current_dir(root)
        .output()
        .expect("git runs");
    assert!(out.status.success(), "git ls-files failed");
    out.stdout
        .split(|&b| b == 0)
        .filter(|b| !b.is_empty())
        .map(|b| root.join(String::from_utf8_lossy(b).as_ref()))
        .filter(|p| p.exists())
        .collect()
}

#[test]
fn every_path_the_markdown_names_exists() {
    let root = root();
    let files = markdown_files(&root);
    assert!(files.len() >= 8, "the Markdown files: {files:?}");
    let mut report = String::new();
    let mut seen = 0;
    for md in &files {
        let text = std::fs::read_to_string(md).unwrap();
        for named in docs::named_paths(&text) {
            seen += 1;
            if let Some(problem) = docs::missing(&root, md, &named.path) {
                let shown = md.strip_prefix(&root).unwrap_or(md);
                report += &format!("{}:{}: {problem}\n", shown.display(), named.line);
            }
        }
    }
    assert!(seen > 100, "only {seen} paths named");
    assert!(report.is_empty(), "paths named but missing:\n{report}");
}

#[test]
fn the_path_check_finds_a_path_that_is_gone() {
    let root = root();
    let md = root.join("docs/architecture.md");
    assert_eq!(docs::missing(&root, &md, "engine/src/rotation.rs"), None);
    assert_eq!(
        docs::missing(&root, &md, "cli.md"),
        None,
        "beside the Markdown file"
    );
    assert_eq!(docs::missing(&root, &md, "../README.md"), None);
    assert_eq!(
        docs::missing(&root, &md, "target/golden/"),
        None,
        "made by a build"
    );
    assert_eq!(docs::missing(&root, &md, "fuzz/inputs/TARGET/"), None);
    assert!(docs::missing(&root, &md, "engine/src/transition.rs").is_some());
    assert!(docs::missing(&root, &md, "docs/gone.md").is_some());
    assert!(
        docs::missing(&root, &md, "nowhere/at/all.rs").is_some(),
        "a file of ours by its extension"
    );
}

#[test]
fn the_root_tests_are_the_game_crates() {
    let dir = root().join("tests");
    let mut strays = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            if !text.contains("game::") && !text.contains("CARGO_BIN_EXE_ossos") {
                strays.push(path.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    strays.sort();
    assert!(
        strays.is_empty(),
        "tests/ holds tests of neither the game crate nor the binary: {strays:?}"
    );
}

/// Crates the simulation must never depend on, directly or not.
const FORBIDDEN: [&str; 3] = ["wgpu", "winit", "gilrs"];

/// The names of every crate in `cargo tree -p PACKAGE -e normal`.
fn tree(package: &str) -> Vec<String> {
    let out = Command::new(env!("CARGO"))
        .args([
            "tree",
            "--offline",
            "-p",
            package,
            "-e",
            "normal",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .current_dir(root())
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_simulation_depends_on_neither_the_gpu_nor_the_window_nor_the_gamepad() {
    let crates = tree("sim");
    assert!(crates.iter().any(|c| c == "engine"), "sim depends on the engine");
    for bad in FORBIDDEN {
        assert!(!crates.iter().any(|c| c == bad), "sim depends on {bad}");
    }
}

#[test]
fn the_boundary_check_sees_the_forbidden_crates_where_they_are() {
    let crates = tree("game");
    for bad in FORBIDDEN {
        assert!(crates.iter().any(|c| c == bad), "game depends on {bad}");
    }
}
