//! Deterministic replays: golden replays reproduce their hashes, an altered
//! input fails at exactly its tick, and bad replay files are refused
//! cleanly (runs repeating across runs and builds: `game/sim/tests/hashes.rs`).

use std::path::{Path, PathBuf};
use std::process::Command;

use sim::Content;
use sim::replay::{InputRecord, Replay, assets_hash, verify};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn content() -> Content {
    Content::load(&root().join("assets")).unwrap()
}

fn golden(name: &str) -> PathBuf {
    root().join("tests/replays").join(name)
}

const GOLDEN: [&str; 3] = [
    "autopilot_seed1.replay",
    "idle_seed2.replay",
    "autopilot_seed3.replay",
];

fn ossos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn golden_replays_reproduce_their_stored_hashes() {
    for name in GOLDEN {
        let path = golden(name);
        let out = ossos(&["replay", &path.display().to_string()]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let replay = sim::replay::load(&path).unwrap();
        assert_eq!(
            text.trim(),
            format!("replay ok: {} ticks, hash {:016x}", replay.ticks, replay.end_hash),
            "{name}"
        );
    }
}

#[test]
fn an_altered_input_fails_at_exactly_its_tick() {
    let content = content();
    let assets = assets_hash(&root().join("assets")).unwrap();
    let original = sim::replay::load(&golden("autopilot_seed1.replay")).unwrap();
    assert!(verify(&content, &original, assets).unwrap().is_ok());
    for tick in [1u64, 77, 600, 1799] {
        let mut altered = original.clone();
        let i = altered.inputs.partition_point(|r| r.tick < tick);
        let before = altered.inputs[..i].last().copied().unwrap_or(InputRecord {
            tick: 0,
            move_x: 0,
            move_y: 0,
            yaw: 0,
            buttons: 0,
        });
        let at = altered
            .inputs
            .get(i)
            .filter(|r| r.tick == tick)
            .copied()
            .unwrap_or(before);
        let changed = InputRecord {
            tick,
            move_x: at.move_x.wrapping_add(37),
            ..at
        };
        if altered.inputs.get(i).is_some_and(|r| r.tick == tick) {
            altered.inputs[i] = changed;
        } else {
            altered.inputs.insert(i, changed);
            // Only that tick changes: the next tick returns to the recording.
            if altered.inputs.get(i + 1).is_none_or(|r| r.tick != tick + 1) && tick < altered.ticks {
                altered.inputs.insert(i + 1, InputRecord { tick: tick + 1, ..at });
            }
        }
        let reparsed = Replay::parse("altered", altered.to_text().as_bytes()).unwrap();
        let divergence = verify(&content, &reparsed, assets).unwrap().unwrap_err();
        assert_eq!(divergence.tick, tick, "{}", divergence.report);
        assert!(
            divergence.report.contains("character 0 (player)"),
            "{}",
            divergence.report
        );
    }
}

#[test]
fn an_altered_fingerprint_alone_is_named_as_such() {
    let content = content();
    let assets = assets_hash(&root().join("assets")).unwrap();
    let mut altered = sim::replay::load(&golden("idle_seed2.replay")).unwrap();
    altered.prints[99] ^= 1;
    let reparsed = Replay::parse("altered", altered.to_text().as_bytes()).unwrap();
    let divergence = verify(&content, &reparsed, assets).unwrap().unwrap_err();
    assert_eq!(divergence.tick, 100);
    assert!(
        divergence.report.starts_with(
            "first diverging tick: 100\nat the checkpoint of tick 120:\n  the state agrees with the checkpoint: only the fingerprint stored for the first diverging tick differs"
        ),
        "{}",
        divergence.report
    );
}

fn write_temp(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ossos-replays-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn refused(name: &str, bytes: &[u8], needle: &str) {
    let p = write_temp(name, bytes);
    let out = ossos(&["replay", &p.display().to_string()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{name}: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(err.starts_with(&format!("{}:", p.display())), "{name}: {err}");
    assert!(err.contains(needle), "{name}: `{err}` lacks `{needle}`");
}

#[test]
fn bad_replay_files_are_refused_without_a_panic() {
    let good = std::fs::read(golden("idle_seed2.replay")).unwrap();
    let text = String::from_utf8(good.clone()).unwrap();
    refused("truncated.replay", &good[..good.len() * 2 / 3], "cut short");
    refused("header_only.replay", &good[..60], "truncated");
    let mut corrupt = good.clone();
    let k = corrupt.len() / 2;
    corrupt[k] = if corrupt[k] == b'7' { b'8' } else { b'7' };
    refused("corrupted.replay", &corrupt, "");
    refused(
        "version.replay",
        text.replace("ossos-replay 3", "ossos-replay 9").as_bytes(),
        "version 9",
    );
    refused(
        "absurd_ticks.replay",
        text.replace("end 1200", "end 99999999999999").as_bytes(),
        "end at tick 99999999999999",
    );
    refused(
        "absurd_count.replay",
        text.replace("characters 10", "characters 4000000000").as_bytes(),
        "characters",
    );
    refused("not_a_replay.replay", b"\x89PNG\r\n\x1a\n", "");
    refused("empty.replay", b"", "truncated");
    // Recorded with other assets: the header's assets hash differs.
    let other = Replay {
        assets: 1,
        ..sim::replay::load(&golden("idle_seed2.replay")).unwrap()
    };
    refused(
        "assets.replay",
        other.to_text().as_bytes(),
        "the assets changed since this replay was recorded",
    );
}

#[test]
fn check_validates_replays() {
    let out = ossos(&["check", &golden("idle_seed2.replay").display().to_string()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
