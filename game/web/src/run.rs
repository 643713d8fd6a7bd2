//! What the page runs, on the assets in `assets` (the bundle's folder in the
//! browser, the repository's on a native test).

use std::path::Path;

use sim::Content;
use sim::autopilot::Autopilot;
use sim::input::TickInput;
use sim::replay::{self, Recorder};
use sim::world::World;

/// A headless run's settings, as the page's query gives them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Headless {
    /// Ticks to run.
    pub ticks: u64,
    /// The arena's seed.
    pub seed: u64,
    /// Whether the autopilot plays (else nobody).
    pub autopilot: bool,
}

/// What a headless run gives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ran {
    /// `state-hash HEX`, exactly as `ossos play --headless` prints it last.
    pub hash_line: String,
    /// The run's recording, a replay file's text (`ossos replay` verifies it).
    pub recording: String,
}

/// Runs `run` as `ossos play --headless --ticks N --seed S [--autopilot]
/// --record` does. Errors are the contract's `PATH:LINE: message`.
pub fn headless(assets: &Path, run: Headless) -> Result<Ran, String> {
    let content = Content::load(assets).map_err(|e| e.to_string())?;
    let mut world = World::new(&content, run.seed).map_err(|e| e.to_string())?;
    let hash = replay::assets_hash(assets).map_err(|e| e.to_string())?;
    let mut recorder = Recorder::new(run.seed, hash, world.characters.len());
    let mut pilot = Autopilot::default();
    for _ in 0..run.ticks {
        let input = if run.autopilot {
            pilot.input(&world, &content)
        } else {
            TickInput::default()
        };
        world.step(&content, input);
        recorder.tick(&world, input);
    }
    Ok(Ran {
        hash_line: format!("state-hash {:016x}", world.state_hash()),
        recording: recorder.replay().to_text(),
    })
}

/// Verifies the replay file `bytes` (named `name` in messages) as `ossos
/// replay` does: `replay ok: T ticks, hash HEX`, or the error its command
/// prints (`NAME:LINE: ...`, a divergence's tick).
pub fn verify(assets: &Path, name: &str, bytes: &[u8]) -> Result<String, String> {
    let recorded = replay::Replay::parse(name, bytes).map_err(|e| e.to_string())?;
    replay::complete(Path::new(name), &recorded).map_err(|e| e.to_string())?;
    let content = Content::load(assets).map_err(|e| e.to_string())?;
    let hash = replay::assets_hash(assets).map_err(|e| e.to_string())?;
    match replay::verify(&content, &recorded, hash) {
        Err(why) => Err(format!("{name}:0: {why}")),
        Ok(Ok((ticks, hash))) => Ok(format!("replay ok: {ticks} ticks, hash {hash:016x}")),
        Ok(Err(d)) => Err(format!(
            "{name}:0: replay diverged at tick {}\n{}",
            d.tick, d.report
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assets() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
    }

    #[test]
    fn a_run_is_recorded_and_its_recording_verifies() {
        let run = Headless {
            ticks: 120,
            seed: 3,
            autopilot: true,
        };
        let ran = headless(&assets(), run).unwrap();
        assert!(
            ran.hash_line.starts_with("state-hash ") && ran.hash_line.len() == 27,
            "{}",
            ran.hash_line
        );
        assert_eq!(headless(&assets(), run).unwrap(), ran);
        let ok = verify(&assets(), "run.replay", ran.recording.as_bytes()).unwrap();
        assert_eq!(ok, format!("replay ok: 120 ticks, hash {}", &ran.hash_line[11..]));
    }

    #[test]
    fn a_bad_replay_and_missing_assets_name_their_file() {
        let e = verify(&assets(), "bad.replay", b"nonsense\n").unwrap_err();
        assert!(e.starts_with("bad.replay:1: "), "{e}");
        let run = Headless {
            ticks: 1,
            seed: 1,
            autopilot: false,
        };
        let e = headless(Path::new("no/such/assets"), run).unwrap_err();
        assert!(e.starts_with("no/such/assets/"), "{e}");
        let ran = headless(&assets(), Headless { ticks: 60, ..run }).unwrap();
        let cut = &ran.recording[..ran.recording.find("end ").unwrap()];
        let e = verify(&assets(), "cut.replay", cut.as_bytes()).unwrap_err();
        assert_eq!(
            e,
            "cut.replay:0: the recording was cut short (it has no end): it holds 60 ticks up to its last checkpoint"
        );
    }
}
