//! `ossos play --headless --trace FILE.csv` as outside tools see it
//! (`docs/cli.md`): the header, one row per tick, character and joint of the
//! body's own skeleton in world coordinates, reproducible to the byte; its
//! errors (`PATH:0: cannot write: ...`, status 1, nothing left behind); and
//! `ossos feet` over a trace.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use engine::Skeleton;
use glam::{DQuat, DVec3};
use sim::autopilot::Autopilot;
use sim::{Content, World};

const HEADER: &str = "tick,character,body,joint,x,y,z,ground";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn content() -> Content {
    Content::load(&root().join("assets")).unwrap()
}

fn ossos(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args(args)
        .env("OSSOS_ASSETS", root().join("assets"))
        .output()
        .expect("the ossos binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh folder of its own for test `name`.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ossos-trace-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `play --headless --trace PATH` with `extra` options; returns the
/// output and the trace's text.
fn traced(path: &Path, ticks: u64, extra: &[&str]) -> (Output, String) {
    let ticks = ticks.to_string();
    let shown = path.display().to_string();
    let mut args = vec![
        "play",
        "--headless",
        "--ticks",
        &ticks,
        "--seed",
        "1",
        "--trace",
        &shown,
    ];
    args.extend_from_slice(extra);
    let out = ossos(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(path).unwrap();
    (out, csv)
}

/// The body's own skeleton of every character of the world for seed 1.
fn skeletons(content: &Content) -> Vec<(String, Skeleton)> {
    let world = World::new(content, 1).unwrap();
    world
        .characters
        .iter()
        .map(|c| {
            let b = &content.bodies[c.body];
            (b.name.clone(), Skeleton::load(&b.points).unwrap())
        })
        .collect()
}

/// A number as the contract prints it: 6 decimals, never `-0.000000`.
fn number(field: &str) -> f64 {
    let (_, decimals) = field.split_once('.').expect("a decimal point");
    assert_eq!(decimals.len(), 6, "{field}");
    assert_ne!(field, "-0.000000");
    field.parse().unwrap()
}

#[test]
fn the_trace_has_the_header_and_a_row_per_tick_character_and_joint() {
    let content = content();
    let bodies = skeletons(&content);
    let dir = folder("rows");
    let ticks = 20;
    let (_, csv) = traced(&dir.join("t.csv"), ticks, &[]);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let rows: Vec<&str> = lines.collect();
    let joints: usize = bodies.iter().map(|(_, s)| s.len()).sum();
    assert_eq!(rows.len() as u64, ticks * joints as u64);
    assert!(csv.ends_with('\n'));
    // Ticks 1..=N, characters by index, joints in the body's file order.
    let mut it = rows.iter();
    for tick in 1..=ticks {
        for (i, (body, skeleton)) in bodies.iter().enumerate() {
            for joint in skeleton.joints() {
                let row = it.next().unwrap();
                let f: Vec<&str> = row.split(',').collect();
                assert_eq!(f.len(), 8, "{row}");
                assert_eq!(f[0].parse::<u64>().unwrap(), tick, "{row}");
                assert_eq!(f[1].parse::<usize>().unwrap(), i, "{row}");
                assert_eq!((f[2], f[3]), (body.as_str(), joint.name.as_str()), "{row}");
                for v in &f[4..] {
                    assert!(number(v).is_finite(), "{row}");
                }
                assert_eq!(f[7], "0.000000", "the arena is flat: {row}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_same_seed_gives_the_same_trace_to_the_byte_and_the_same_run() {
    let dir = folder("repeat");
    let (a_out, a) = traced(&dir.join("a.csv"), 300, &["--autopilot"]);
    let record = dir.join("b.replay").display().to_string();
    let (b_out, b) = traced(&dir.join("b.csv"), 300, &["--autopilot", "--record", &record]);
    assert!(a == b, "two runs of seed 1 trace differently");
    // Tracing changes nothing of the run: the same hash as without it.
    let plain = ossos(&[
        "play",
        "--headless",
        "--ticks",
        "300",
        "--seed",
        "1",
        "--autopilot",
    ]);
    assert_eq!(text(&a_out.stdout), text(&plain.stdout));
    assert_eq!(
        text(&b_out.stdout).lines().last(),
        text(&plain.stdout).lines().last()
    );
    let replay = ossos(&["replay", &record]);
    assert_eq!(replay.status.code(), Some(0), "{}", text(&replay.stderr));
    // Nothing but the files asked for is left in the folder.
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["a.csv", "b.csv", "b.replay"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_root_stands_at_the_position_and_the_feet_on_the_ground() {
    let content = content();
    let bodies = skeletons(&content);
    let dir = folder("root");
    let ticks = 240;
    let (_, csv) = traced(&dir.join("t.csv"), ticks, &["--autopilot"]);
    let row = |tick: u64, character: usize, joint: &str| -> DVec3 {
        let head = format!("{tick},{character},{},{joint},", bodies[character].0);
        let line = csv.lines().find(|l| l.starts_with(&head)).unwrap();
        let f: Vec<f64> = line.split(',').skip(4).map(number).collect();
        DVec3::new(f[0], f[1], f[2])
    };
    // The world as the trace saw it, tick by tick.
    let mut world = World::new(&content, 1).unwrap();
    let mut pilot = Autopilot::default();
    for tick in 1..=ticks {
        let input = pilot.input(&world, &content);
        world.step(&content, input);
        if tick % 60 != 0 && tick != 1 {
            continue;
        }
        for (i, c) in world.characters.iter().enumerate() {
            let (_, skeleton) = &bodies[i];
            let retarget = &content.bodies[c.body].retarget;
            let hip = skeleton.joints()[skeleton.root()].rest;
            // D6: the root offset at the body's scale, then the heading and
            // the position.
            let local = hip + retarget.root_offset(c.root_offset);
            let want = DQuat::from_rotation_y(c.heading()) * local + c.position;
            let got = row(tick, i, &skeleton.joints()[skeleton.root()].name);
            assert!(
                (got - want).length() < 2e-6,
                "tick {tick} character {i}: root {got} vs {want}"
            );
        }
    }
    // At tick 1 everyone stands near its rest pose: the feet on the ground.
    for (i, (body, skeleton)) in bodies.iter().enumerate() {
        for name in ["lshin", "lfoot", "rshin", "rfoot"] {
            let rest = skeleton.joints()[skeleton.find(name).unwrap()].rest.y;
            let y = row(1, i, name).y;
            assert!((y - rest).abs() < 0.03, "{body} {i} {name}: y {y}, rest {rest}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `play --trace PATH` fails with `PATH:0: cannot write: ...` and status 1;
/// returns the first error line.
fn refused(path: &Path) -> String {
    let shown = path.display().to_string();
    let out = ossos(&["play", "--headless", "--ticks", "5", "--trace", &shown]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{shown}: {err}");
    assert!(!err.contains("panicked"), "{shown}: {err}");
    let first = err.lines().next().unwrap_or_default().to_owned();
    let prefix = format!("{shown}:0: cannot write: ");
    assert!(
        first.starts_with(&prefix),
        "expected `{prefix}...`, got `{first}`"
    );
    first
}

/// The names in `dir` that look like a trace's temporary file.
fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".partial-"))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn unwritable_traces_are_refused_and_leave_nothing() {
    let dir = folder("errors");
    // A folder that does not exist.
    let missing = dir.join("no/such/folder/t.csv");
    assert!(refused(&missing).ends_with("No such file or directory (os error 2)"));
    assert!(!missing.exists());
    // A folder.
    assert!(refused(&dir).ends_with("it is a folder"));
    // Under a file, as if it were a folder.
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    assert!(refused(&file.join("t.csv")).ends_with("Not a directory (os error 20)"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    // A folder without write permission (root writes anyway: then skipped).
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    set_mode(&locked, 0o555);
    if std::fs::write(locked.join("probe"), "").is_err() {
        assert!(refused(&locked.join("t.csv")).ends_with("Permission denied (os error 13)"));
        assert!(std::fs::read_dir(&locked).unwrap().next().is_none());
    } else {
        eprintln!("skipped the read-only folder: this user writes into it");
    }
    set_mode(&locked, 0o755);
    // A read-only file is refused as a plain write would refuse it, and kept.
    let readonly = dir.join("readonly.csv");
    std::fs::write(&readonly, "kept").unwrap();
    set_mode(&readonly, 0o444);
    if std::fs::OpenOptions::new().write(true).open(&readonly).is_err() {
        assert!(refused(&readonly).ends_with("Permission denied (os error 13)"));
        assert_eq!(std::fs::read_to_string(&readonly).unwrap(), "kept");
    } else {
        eprintln!("skipped the read-only file: this user writes into it");
    }
    // Where even root may not create files.
    let sys = Path::new("/sys/kernel");
    if sys.is_dir() && std::fs::write(sys.join("ossos-probe"), "").is_err() {
        let t = sys.join("ossos-trace.csv");
        assert!(refused(&t).ends_with("Permission denied (os error 13)"));
        assert!(!t.exists());
    }
    assert_eq!(partials(&dir), Vec::<String>::new());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_full_disk_is_refused_and_the_device_kept() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let before = partials(Path::new("/dev"));
    assert!(refused(full).ends_with("No space left on device (os error 28)"));
    assert!(refused(&full.join("t.csv")).ends_with("Not a directory (os error 20)"));
    // Still the device, and nothing left beside it.
    assert!(!std::fs::metadata(full).unwrap().is_file());
    assert_eq!(partials(Path::new("/dev")), before);
}

#[test]
fn trace_goes_with_headless() {
    let out = ossos(&["play", "--ticks", "5", "--trace", "t.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("--headless"), "{}", text(&out.stderr));
}

#[test]
fn feet_reports_every_body_and_foot_joint_of_a_trace() {
    let content = content();
    let dir = folder("feet");
    let path = dir.join("t.csv");
    traced(&path, 240, &["--autopilot"]);
    let out = ossos(&["feet", &path.display().to_string()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    let lines: Vec<&str> = report.lines().collect();
    let mut names: Vec<&str> = content.bodies.iter().map(|b| b.name.as_str()).collect();
    names.sort_unstable();
    assert_eq!(lines.len(), names.len() * 4, "{report}");
    let keys = [
        "ticks",
        "planted",
        "plants",
        "slide_tick",
        "slide_plant",
        "slide_plant_max",
        "sink_ticks",
        "sink_max",
        "sink_mean",
        "swings",
        "lift_min",
        "lift_mean",
    ];
    for (k, line) in lines.iter().enumerate() {
        let f: Vec<&str> = line.split(' ').collect();
        assert_eq!(f.len(), 2 + keys.len(), "{line}");
        assert_eq!(f[0], names[k / 4], "{line}");
        assert_eq!(f[1], ["lshin", "lfoot", "rshin", "rfoot"][k % 4], "{line}");
        for (field, key) in f[2..].iter().zip(keys) {
            let (name, value) = field.split_once('=').unwrap();
            assert_eq!(name, key, "{line}");
            if value != "-" && !matches!(key, "ticks" | "planted" | "plants" | "sink_ticks" | "swings") {
                number(value);
            }
        }
    }
    // The report, like the trace, is the same every time.
    let again = ossos(&["feet", &path.display().to_string()]);
    assert_eq!(text(&again.stdout), report);
    // A missing trace and a file that is not one are named.
    let missing = dir.join("none.csv").display().to_string();
    let out = ossos(&["feet", &missing]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).starts_with(&format!("{missing}:0: cannot read: ")));
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "x,y\n").unwrap();
    let out = ossos(&["feet", &bad.display().to_string()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).starts_with(&format!("{}:1: not a trace", bad.display())));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

#[cfg(not(unix))]
fn set_mode(_: &Path, _: u32) {}

/// The foot report of a minute of the arena (autopilot, seed `seed`) as
/// (body, joint, key, value) for its numeric fields.
fn minute_report(dir: &Path, seed: &str, extra: &[&str]) -> Vec<(String, String, String, Option<f64>)> {
    let path = dir.join(format!("minute{seed}{}.csv", extra.len()));
    let shown = path.display().to_string();
    let mut args = vec![
        "play",
        "--headless",
        "--ticks",
        "3600",
        "--seed",
        seed,
        "--autopilot",
        "--trace",
        &shown,
    ];
    args.extend_from_slice(extra);
    let out = ossos(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = ossos(&["feet", &shown]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    std::fs::remove_file(&path).unwrap();
    let mut v = Vec::new();
    for line in text(&out.stdout).lines() {
        let f: Vec<&str> = line.split(' ').collect();
        for field in &f[2..] {
            let (key, value) = field.split_once('=').unwrap();
            v.push((
                f[0].to_owned(),
                f[1].to_owned(),
                key.to_owned(),
                value.parse().ok(),
            ));
        }
    }
    v
}

/// D10 on flat ground: over a simulated minute of every body walking,
/// running, turning, starting, stopping, sparring and being hit, planted
/// ankles and toes slide at most 0.5 mm a planted tick in the mean and
/// 8 mm a plant in the mean (whole-body strikes step and turn on planted
/// feet: the giant's toes reach 7 mm), nothing sinks more than 5 mm below its rest
/// height, and a swinging toe keeps 5 mm off the ground. With the feet
/// switched off (the same minute), the slides and sinks that motivated it
/// are there, so the test can tell the two apart.
#[test]
fn planted_feet_stay_planted_for_a_simulated_minute() {
    let dir = folder("planted");
    for seed in ["1", "2"] {
        let on = minute_report(&dir, seed, &[]);
        let get = |r: &[(String, String, String, Option<f64>)], key: &str| -> Vec<(String, f64)> {
            r.iter()
                .filter(|(_, _, k, _)| k == key)
                .filter_map(|(b, j, _, v)| v.map(|v| (format!("{b} {j}"), v)))
                .collect()
        };
        for (what, v) in get(&on, "slide_tick") {
            assert!(v <= 0.0005, "seed {seed} {what}: slides {v} m a planted tick");
        }
        for (what, v) in get(&on, "slide_plant") {
            assert!(v <= 0.008, "seed {seed} {what}: slides {v} m a plant");
        }
        for (what, v) in get(&on, "sink_max") {
            assert!(v <= 0.005, "seed {seed} {what}: sinks {v} m");
        }
        let lifts = get(&on, "lift_min");
        assert_eq!(lifts.len(), 16, "every foot joint swings");
        for (what, v) in lifts.iter().filter(|(w, _)| w.ends_with("foot")) {
            assert!(
                *v >= 0.005,
                "seed {seed} {what}: the swinging toe comes {v} m near the ground"
            );
        }
        let off = minute_report(&dir, seed, &["--feet", "off"]);
        let worst = |r, key| get(r, key).iter().map(|(_, v)| *v).fold(0.0, f64::max);
        assert!(
            worst(&off, "slide_tick") > 0.002,
            "without planted feet the toes slide"
        );
        assert!(
            worst(&off, "sink_max") > 0.02,
            "without planted feet the toes sink"
        );
    }
}

/// D10 on the ramp and the steps (`sim::world::terrain`): over a simulated
/// minute in which the robot's patrol and the player cross them, every
/// foot joint over a raised piece stays within 1 cm of the surface (no
/// sink) and slides at most 1 mm a planted tick in the mean.
#[test]
fn feet_follow_the_ramp_and_the_steps() {
    let content = content();
    let dir = folder("terrain");
    let path = dir.join("t.csv");
    let (_, csv) = traced(&path, 3600, &["--autopilot"]);
    let rests: std::collections::BTreeMap<(String, String), f64> = content
        .bodies
        .iter()
        .flat_map(|b| {
            let s = Skeleton::load(&b.points).unwrap();
            ["lshin", "lfoot", "rshin", "rfoot"].map(|j| {
                (
                    (b.name.clone(), j.to_owned()),
                    s.joints()[s.find(j).unwrap()].rest.y,
                )
            })
        })
        .collect();
    let over = |x: f64, z: f64| {
        sim::world::terrain::PIECES
            .iter()
            .any(|p| p.height(x, z).is_some())
    };
    // Per (character, joint): the last row, and the planted slides and ticks.
    let mut last: std::collections::BTreeMap<(String, String), (f64, f64, bool)> = Default::default();
    let (mut slide, mut planted, mut deepest, mut rows) = (0.0, 0u64, 0.0f64, 0u64);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let Some(rest) = rests.get(&(f[2].to_owned(), f[3].to_owned())) else {
            continue;
        };
        let [x, y, z, ground] = [4, 5, 6, 7].map(|k| f[k].parse::<f64>().unwrap());
        let key = (f[1].to_owned(), f[3].to_owned());
        let low = (y - ground - rest).abs() <= 0.005;
        if over(x, z) {
            rows += 1;
            deepest = deepest.max(ground + rest - y);
            if let Some(&(px, pz, was_low)) = last.get(&key)
                && low
                && was_low
            {
                slide += ((x - px).powi(2) + (z - pz).powi(2)).sqrt();
                planted += 1;
            }
        }
        last.insert(key, (x, z, low));
    }
    assert!(
        rows > 1000 && planted > 300,
        "the terrain was crossed: {rows} rows, {planted} planted"
    );
    assert!(deepest <= 0.01, "a foot joint sank {deepest} m into the terrain");
    let mean = slide / planted as f64;
    assert!(mean <= 0.001, "feet slid {mean} m a planted tick on the terrain");
    std::fs::remove_dir_all(&dir).unwrap();
}
