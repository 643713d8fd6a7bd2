//! Every committed fuzz input (`game/sim/fuzz/inputs/TARGET/`: seeds made
//! by hand, about 40 of the last long run's minimised corpus spread over
//! its sizes, and any crash kept as a regression) run through its target's
//! own check on stable Rust, so that what fuzzing once found stays fixed.

#[path = "../fuzz/checks.rs"]
mod checks;

use std::path::Path;

/// Runs `check` on every file of `inputs/TARGET`, naming the one that fails.
fn replay_inputs(target: &str, check: fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/inputs")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        if std::panic::catch_unwind(|| check(&bytes)).is_err() {
            panic!("fuzz input {} fails its check", f.display());
        }
    }
    files.len()
}

#[test]
fn every_committed_replay_input_passes() {
    assert!(replay_inputs("replay", checks::replay) > 0);
}

#[test]
fn every_committed_table_input_passes() {
    assert!(replay_inputs("table", checks::table) > 0);
}

#[test]
fn every_committed_machine_input_passes() {
    assert!(replay_inputs("machine", checks::machine) > 0);
}

#[test]
fn every_committed_body_input_passes() {
    assert!(replay_inputs("body", checks::body) > 0);
}
