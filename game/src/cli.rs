//! The `ossos` command line (technique.md part 3). Its output format is a
//! contract: numbers with 6 decimals, joints in the reference file's order,
//! errors on stderr as `PATH:LINE: message` with exit status 1.

use std::io::Write;
use std::num::NonZeroU32;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};
use engine::pose::joint_positions;
use engine::{Pose, Skeleton, Transition};
use glam::{DQuat, DVec3};

use crate::check;

/// Ossos: hierarchical skeletal animation, after Camilo, Hodge, Martins and
/// Sztajnberg (UERJ).
#[derive(Debug, Parser)]
#[command(name = "ossos", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate content: point files (.pts), models (.obj with the .pts of
    /// the same stem), transition tables (table.toml), bodies (body.toml),
    /// state machines (machines/*.toml) and replays (.replay), as files or
    /// folders (recursively). Every `.pts` in a folder holding a `rest.pts`
    /// must be a pose of it: the same joints with the same parents.
    Check {
        /// Files or folders.
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
    /// Print the key frame of every joint for the transition A -> B, one
    /// line per joint in the reference file's order: `NAME ANGLE AX AY AZ`
    /// (radians, the axis in the joint's frame at A).
    Transition {
        /// The reference (rest) pose.
        #[arg(long)]
        rest: PathBuf,
        /// The start pose A.
        #[arg(long)]
        from: PathBuf,
        /// The end pose B.
        #[arg(long)]
        to: PathBuf,
    },
    /// Print the skeleton at fraction T of A -> B, one line per joint in the
    /// reference file's order: `NAME X Y Z` (metres, the reference's bone
    /// lengths).
    Pose {
        /// The reference (rest) pose.
        #[arg(long)]
        rest: PathBuf,
        /// The start pose A [default: the reference pose].
        #[arg(long)]
        from: Option<PathBuf>,
        /// The end pose B.
        #[arg(long)]
        to: PathBuf,
        /// The fraction of the transition, from 0 (A) to 1 (B).
        #[arg(long, default_value_t = 1.0, value_parser = parse_fraction)]
        t: f64,
    },
    /// Run the demo: a window, or with --headless the same simulation with
    /// no window, printing `state-hash HEX` as its last line.
    Play {
        /// No window: simulate as fast as possible.
        #[arg(long)]
        headless: bool,
        /// Ticks to simulate (60 per second); headless default 600.
        #[arg(long)]
        ticks: Option<u64>,
        /// The seed of every character's random stream.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Record the run to this replay file.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Let a scripted player play (headless runs, tests, demos).
        #[arg(long)]
        autopilot: bool,
    },
    /// Replay a recorded run headless as fast as possible, verifying every
    /// stored hash; prints `replay ok: T ticks, hash HEX`. On a mismatch:
    /// status 1, the first diverging tick and what differs.
    Replay {
        /// The replay file.
        file: PathBuf,
        /// Show it in the window instead (not verified).
        #[arg(long)]
        window: bool,
        /// Also write the state dump of a divergence here.
        #[arg(long)]
        dump: Option<PathBuf>,
    },
    /// Render the demo scene at a tick, headless, to a PNG.
    Shot {
        /// The PNG to write.
        #[arg(long)]
        out: PathBuf,
        /// The tick to show.
        #[arg(long, default_value_t = 240)]
        tick: u64,
        /// The seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Width x height in pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Draw the skeleton overlay and labels.
        #[arg(long)]
        overlay: bool,
        /// Instead, every pose on every body, front and side, in cells of
        /// this many pixels (the assets' rendered contact sheet).
        #[arg(long)]
        contact_sheet: Option<u32>,
    },
    /// Regenerate the demo's content (point files, table, bodies, contact
    /// sheet) into a folder, deterministically: `ossos author assets`.
    Author {
        /// The folder to write (created if missing).
        out: PathBuf,
    },
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{text}' is not a size WIDTHxHEIGHT (each 16 to 8192)");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if (16..=8192).contains(&w) && (16..=8192).contains(&h) {
        Ok((w, h))
    } else {
        Err(bad())
    }
}

fn parse_fraction(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(t) if (0.0..=1.0).contains(&t) => Ok(t),
        _ => Err(format!("'{text}' is not a number from 0 to 1")),
    }
}

/// Runs a parsed command line, writing results to `out` and errors to
/// `err`. Returns the process exit status.
pub fn run(cli: Cli, out: &mut dyn Write, err: &mut dyn Write) -> i32 {
    let result = match cli.command {
        None => crate::app::run_window(&assets_dir(), crate::app::WindowRun::default()).map(|()| 0),
        Some(Command::Play {
            headless: false,
            ticks,
            seed,
            record,
            autopilot,
        }) => crate::app::run_window(
            &assets_dir(),
            crate::app::WindowRun {
                seed,
                max_ticks: ticks,
                record,
                autopilot,
                script: None,
            },
        )
        .map(|()| 0),
        Some(Command::Play {
            headless: true,
            ticks,
            seed,
            record,
            autopilot,
        }) => play_headless(ticks.unwrap_or(600), seed, record.as_deref(), autopilot, out).map(|()| 0),
        Some(Command::Replay { file, window, dump }) => replay(&file, window, dump.as_deref(), out),
        Some(Command::Shot {
            out: file,
            contact_sheet: Some(cell),
            ..
        }) => crate::app::contact_sheet(&assets_dir(), &file, cell.clamp(32, 1024)).map(|()| 0),
        Some(Command::Shot {
            out: file,
            tick,
            seed,
            size,
            overlay,
            contact_sheet: None,
        }) => crate::app::shot(&assets_dir(), &file, tick, seed, size, overlay).map(|()| 0),
        Some(Command::Check { paths }) => check::run(&paths, out).map(|()| 0),
        Some(Command::Transition { rest, from, to }) => transition(&rest, &from, &to, out).map(|()| 0),
        Some(Command::Pose { rest, from, to, t }) => pose(&rest, from.as_deref(), &to, t, out).map(|()| 0),
        Some(Command::Author { out: dir }) => author(&dir, out).map(|()| 0),
    };
    match result {
        Ok(code) => code,
        Err(messages) => {
            for m in messages {
                // Nothing better to do if stderr itself is gone.
                let _ = writeln!(err, "{m}");
            }
            1
        }
    }
}

/// Errors as printed lines, each `PATH:LINE: message`.
pub type Messages = Vec<String>;

fn load_pose(rest: &Skeleton, path: &Path) -> Result<Pose, Messages> {
    let pose = Skeleton::load(path).map_err(|e| vec![e.to_string()])?;
    Pose::from_skeleton(rest, &pose).map_err(|e| vec![e.to_string()])
}

fn transition(rest: &Path, from: &Path, to: &Path, out: &mut dyn Write) -> Result<(), Messages> {
    let rest = Skeleton::load(rest).map_err(|e| vec![e.to_string()])?;
    let (a, b) = (load_pose(&rest, from)?, load_pose(&rest, to)?);
    let tr = Transition::between(&a, &b, NonZeroU32::MIN);
    let mut text = String::new();
    for (joint, kf) in rest.joints().iter().zip(tr.keyframes()) {
        text.push_str(&format!(
            "{} {} {} {} {}\n",
            joint.name,
            fixed(kf.angle),
            fixed(kf.axis.x),
            fixed(kf.axis.y),
            fixed(kf.axis.z)
        ));
    }
    out.write_all(text.as_bytes()).map_err(|e| vec![e.to_string()])
}

fn pose(rest: &Path, from: Option<&Path>, to: &Path, t: f64, out: &mut dyn Write) -> Result<(), Messages> {
    let rest = Skeleton::load(rest).map_err(|e| vec![e.to_string()])?;
    let a = match from {
        Some(path) => load_pose(&rest, path)?,
        None => Pose::rest(&rest),
    };
    let b = load_pose(&rest, to)?;
    let tr = Transition::between(&a, &b, NonZeroU32::MIN);
    let mut locals = vec![DQuat::IDENTITY; rest.len()];
    let mut worlds = locals.clone();
    let mut positions = vec![DVec3::ZERO; rest.len()];
    let root = tr.sample(t, &mut locals);
    joint_positions(&rest, &locals, root, &mut worlds, &mut positions);
    let mut text = String::new();
    for (joint, p) in rest.joints().iter().zip(&positions) {
        text.push_str(&format!(
            "{} {} {} {}\n",
            joint.name,
            fixed(p.x),
            fixed(p.y),
            fixed(p.z)
        ));
    }
    out.write_all(text.as_bytes()).map_err(|e| vec![e.to_string()])
}

/// The assets folder: `$OSSOS_ASSETS`, else `assets` in the current folder,
/// else the source tree's.
#[must_use]
pub fn assets_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("OSSOS_ASSETS") {
        return PathBuf::from(dir);
    }
    let here = PathBuf::from("assets");
    if here.join("skeleton").is_dir() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
    }
}

fn play_headless(
    ticks: u64,
    seed: u64,
    record: Option<&Path>,
    autopilot: bool,
    out: &mut dyn Write,
) -> Result<(), Messages> {
    let io = |e: std::io::Error| vec![e.to_string()];
    let assets = assets_dir();
    let content = crate::content::Content::load(&assets).map_err(|e| vec![e.to_string()])?;
    let mut world = crate::sim::World::new(&content, seed).map_err(|e| vec![e.to_string()])?;
    let mut recorder = match record {
        Some(_) => Some(crate::replay::Recorder::new(
            seed,
            crate::replay::assets_hash(&assets).map_err(|e| vec![e.to_string()])?,
            world.characters.len(),
        )),
        None => None,
    };
    let mut pilot = crate::sim::autopilot::Autopilot::default();
    for _ in 0..ticks {
        let input = if autopilot {
            pilot.input(&world)
        } else {
            crate::sim::input::TickInput::default()
        };
        world.step(&content, input);
        if let Some(r) = &mut recorder {
            r.tick(&world, input);
        }
    }
    if let (Some(path), Some(r)) = (record, &recorder) {
        std::fs::write(path, r.replay().to_text())
            .map_err(|e| vec![format!("{}:0: cannot write: {e}", path.display())])?;
        writeln!(out, "recorded {} ticks to {}", ticks, path.display()).map_err(io)?;
    }
    writeln!(out, "ticks {ticks} seed {seed}").map_err(io)?;
    writeln!(out, "state-hash {:016x}", world.state_hash()).map_err(io)
}

fn replay(file: &Path, window: bool, dump: Option<&Path>, out: &mut dyn Write) -> Result<i32, Messages> {
    let replay = crate::replay::load(file).map_err(|e| vec![e.to_string()])?;
    let assets = assets_dir();
    if window {
        return crate::app::run_window(
            &assets,
            crate::app::WindowRun {
                seed: replay.seed,
                max_ticks: Some(replay.ticks),
                record: None,
                autopilot: false,
                script: Some(replay.inputs.clone()),
            },
        )
        .map(|()| 0);
    }
    let content = crate::content::Content::load(&assets).map_err(|e| vec![e.to_string()])?;
    let hash = crate::replay::assets_hash(&assets).map_err(|e| vec![e.to_string()])?;
    let shown = file.display();
    match crate::replay::verify(&content, &replay, hash) {
        Err(why) => Err(vec![format!("{shown}:0: {why}")]),
        Ok(Ok((ticks, hash))) => {
            writeln!(out, "replay ok: {ticks} ticks, hash {hash:016x}").map_err(|e| vec![e.to_string()])?;
            Ok(0)
        }
        Ok(Err(d)) => {
            if let Some(path) = dump {
                std::fs::write(path, &d.report)
                    .map_err(|e| vec![format!("{}:0: cannot write: {e}", path.display())])?;
            }
            Err(vec![
                format!("{shown}:0: replay diverged at tick {}", d.tick),
                d.report,
            ])
        }
    }
}

fn author(dir: &Path, out: &mut dyn Write) -> Result<(), Messages> {
    let written = crate::author::write_assets(dir).map_err(|e| vec![e])?;
    let triangles: Vec<String> = written
        .triangles
        .iter()
        .map(|(b, t)| format!("{b} {t}"))
        .collect();
    writeln!(
        out,
        "wrote {} files to {} (triangles: {})",
        written.files,
        dir.display(),
        triangles.join(", ")
    )
    .map_err(|e| vec![e.to_string()])
}

/// A number with 6 decimals; a value that rounds to zero prints as
/// `0.000000`, never `-0.000000`.
#[must_use]
pub fn fixed(v: f64) -> String {
    let s = format!("{v:.6}");
    if s == "-0.000000" {
        "0.000000".to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_has_six_decimals_and_no_negative_zero() {
        assert_eq!(fixed(1.0), "1.000000");
        assert_eq!(fixed(-1e-9), "0.000000");
        assert_eq!(fixed(-0.0), "0.000000");
        assert_eq!(fixed(-0.5), "-0.500000");
        assert_eq!(fixed(std::f64::consts::FRAC_1_SQRT_2), "0.707107");
    }

    #[test]
    fn fraction_must_lie_in_zero_to_one() {
        assert_eq!(parse_fraction("0.25"), Ok(0.25));
        assert_eq!(parse_fraction("1"), Ok(1.0));
        for bad in ["-0.1", "1.5", "nan", "x", "inf"] {
            assert!(parse_fraction(bad).is_err(), "{bad}");
        }
    }
}
