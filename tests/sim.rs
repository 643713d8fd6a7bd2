//! The simulation: every state machine reaches every one of its states,
//! runs are deterministic, headless play prints its hash, check refuses a
//! machine asking for a pair the table lacks, and a simulated hour keeps
//! every bone length (its memory: `tests/soak.rs`).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use engine::pose::joint_positions;
use glam::{DQuat, DVec3};
use sim::Content;
use sim::World;
use sim::autopilot::Autopilot;
use sim::input::TickInput;

fn content() -> Content {
    Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")).unwrap()
}

#[test]
fn every_machine_reaches_every_state_for_several_seeds() {
    let content = content();
    for seed in [1, 2, 3] {
        let mut world = World::new(&content, seed).unwrap();
        let mut pilot = Autopilot::default();
        let mut seen: BTreeSet<(usize, usize)> = BTreeSet::new();
        let bound = 30_000;
        for tick in 0..bound {
            let input = pilot.input(&world, &content);
            world.step(&content, input);
            if tick == 5_000 {
                // Hits on the player come from outside its machine.
                world.hit(0, &content);
            }
            for c in &world.characters {
                seen.insert((c.kind, c.base.state));
                if let Some(u) = &c.upper {
                    seen.insert((c.kind, u.state));
                }
            }
        }
        assert_eq!(content.machines.len(), 4);
        for (k, m) in content.machines.iter().enumerate() {
            assert!(
                world.characters.iter().any(|c| c.kind == k),
                "no character runs {}",
                m.name
            );
            for (s, state) in m.states.iter().enumerate() {
                assert!(
                    seen.contains(&(k, s)),
                    "seed {seed}: machine {} never reached state {} in {bound} ticks",
                    m.name,
                    state.name
                );
            }
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_hash_and_another_seed_another() {
    let content = content();
    let run = |seed| {
        let mut w = World::new(&content, seed).unwrap();
        let mut pilot = Autopilot::default();
        for _ in 0..2_000 {
            let i = pilot.input(&w, &content);
            w.step(&content, i);
        }
        w.state_hash()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn headless_play_prints_the_state_hash_last() {
    let out = Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args(["play", "--headless", "--ticks", "300", "--seed", "9"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let last = text.lines().last().unwrap();
    let hex = last.strip_prefix("state-hash ").unwrap();
    assert_eq!(hex.len(), 16);
    let content = content();
    let mut w = World::new(&content, 9).unwrap();
    for _ in 0..300 {
        w.step(&content, TickInput::default());
    }
    assert_eq!(u64::from_str_radix(hex, 16).unwrap(), w.state_hash());
}

#[test]
fn check_refuses_a_machine_asking_for_a_pair_the_table_lacks() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/machines_bad/machines/bad.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_ossos"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with(&format!(
            "{}:12: asks for the transition victory -> crouch",
            path.display()
        )),
        "{err}"
    );
}

/// Runs `ticks` with the autopilot, checking every `every` ticks that no
/// rotation is NaN and every bone keeps its rest length (1e-5 relative).
fn soak(ticks: u64, every: u64) {
    let content = content();
    let s = &content.skeleton;
    let rest: Vec<f64> = (0..s.len()).map(|j| s.bone(j).length()).collect();
    let mut world = World::new(&content, 77).unwrap();
    let mut pilot = Autopilot::default();
    let (mut w, mut p) = (vec![DQuat::IDENTITY; s.len()], vec![DVec3::ZERO; s.len()]);
    let mut now = Vec::new();
    for tick in 0..ticks {
        let i = pilot.input(&world, &content);
        world.step(&content, i);
        if tick % every == 0 {
            for c in &world.characters {
                let locals = c.locals_now(&mut now);
                assert!(locals.iter().all(|q| q.is_finite()), "NaN at tick {tick}");
                assert!(c.position.is_finite() && c.heading().is_finite());
                joint_positions(s, locals, c.root_offset, &mut w, &mut p);
                for (j, want) in rest.iter().enumerate() {
                    if let Some(parent) = s.parent(j) {
                        let got = (p[j] - p[parent]).length();
                        assert!(
                            (got - want).abs() <= 1e-5 * want,
                            "tick {tick} {}: bone {j} {got} vs {want}",
                            c.name
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn ten_simulated_minutes_keep_every_bone() {
    soak(36_000, 7);
}

/// A simulated hour (216,000 ticks), checked every tick: a few seconds in
/// a test build, so CI runs it.
#[test]
fn a_simulated_hour_keeps_every_bone_and_no_nan() {
    soak(216_000, 1);
}

/// The passes that run on several threads (each character reading only
/// itself) give the same bits at any thread count, in smooth motion and
/// the paper's form, with hits landing from outside.
#[test]
fn a_crowd_keeps_its_bits_on_any_number_of_threads() {
    let content = content();
    for smooth in [true, false] {
        let hashes: Vec<u64> = [1, 2, 3]
            .into_iter()
            .map(|threads| {
                let mut world = World::crowd(&content, 3, 300).unwrap();
                world.smooth = smooth;
                world.threads = std::num::NonZeroUsize::new(threads).unwrap();
                let mut pilot = Autopilot::default();
                for t in 0..600 {
                    let input = pilot.input(&world, &content);
                    world.step(&content, input);
                    if t % 97 == 5 {
                        world.hit((t * 7) % 300, &content);
                    }
                }
                world.state_hash()
            })
            .collect();
        assert_eq!(hashes[1], hashes[0], "smooth {smooth}: 2 threads");
        assert_eq!(hashes[2], hashes[0], "smooth {smooth}: 3 threads");
    }
}
