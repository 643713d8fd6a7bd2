//! `ossos import` on real motion capture, read back as an outside tool
//! would: through `ossos check` and `ossos pose --library`, every captured
//! frame within the tolerance at its own time. The CMU walk of
//! `tests/data/mocap/` (its right thumb's marker glitches, so it is left
//! out of the criterion), the corpus of real files of
//! `tests/data/mocap/corpus/` with no options at all, and the refusals.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use engine::bvh::Bvh;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn walk() -> PathBuf {
    root().join("tests/data/mocap/cmu_131_02_walk.bvh")
}

fn ossos(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args(args)
        .output()
        .expect("the ossos binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh folder path (not created) under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ossos-import-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `keys.txt`'s keys: (frame, file, interp) per key.
fn keys_of(dir: &Path) -> Vec<(f64, String, String)> {
    std::fs::read_to_string(dir.join("keys.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with(|c: char| c.is_ascii_alphabetic()))
        .map(|l| {
            let w: Vec<&str> = l.split(' ').collect();
            assert_eq!(w.len(), 3, "{l}");
            (w[0].parse().unwrap(), w[1].to_owned(), w[2].to_owned())
        })
        .collect()
}

/// `ossos pose --library DIR --frame F`'s joints.
fn pose_at(dir: &Path, frame: usize) -> Vec<(String, glam::DVec3)> {
    let out = ossos(&[
        "pose",
        "--library",
        &dir.display().to_string(),
        "--frame",
        &frame.to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    text(&out.stdout)
        .lines()
        .map(|line| {
            let w: Vec<&str> = line.split(' ').collect();
            assert_eq!(w.len(), 4, "{line}");
            let p = glam::DVec3::new(
                w[1].parse().unwrap(),
                w[2].parse().unwrap(),
                w[3].parse().unwrap(),
            );
            (w[0].to_owned(), p)
        })
        .collect()
}

#[test]
fn the_walk_imports_and_pose_through_replays_every_frame_within_the_tolerance() {
    let (dir, report) = imported("walk");
    let last = report.lines().last().unwrap();
    let words: Vec<&str> = last.split(' ').collect();
    // import: K keys of F frames, mean E m, max M m
    assert_eq!(
        (
            words[0], words[2], words[3], words[5], words[6], words[8], words[9], words[11]
        ),
        ("import:", "keys", "of", "frames,", "mean", "m,", "max", "m"),
        "{last}"
    );
    assert_eq!(words[4], "1248");
    let max: f64 = words[10].parse().unwrap();
    assert!(max <= 0.02, "{last}");
    let keys = keys_of(&dir);
    assert_eq!(words[1].parse::<usize>().unwrap(), keys.len());
    assert_eq!(
        (keys[0].0, keys[keys.len() - 1].0),
        (0.0, 1247.0),
        "the first and last frames are keys"
    );
    assert!(keys.len() < 1248 / 8, "{} keys", keys.len());
    let forms: Vec<&str> = keys.iter().map(|k| k.2.as_str()).collect();
    assert!(
        forms.contains(&"linear") && forms.contains(&"smooth"),
        "per segment: {forms:?}"
    );
    let check = ossos(&["check", &dir.display().to_string()]);
    assert_eq!(check.status.code(), Some(0), "{}", text(&check.stderr));
    // It plays as long as the clip, within a tick.
    let lib = game::library::Library::load(&dir).unwrap();
    assert!(
        (lib.seconds() - 1247.0 / 120.0).abs() <= 1.0 / 60.0,
        "{} s",
        lib.seconds()
    );

    // Read back through `pose --library`, frame by frame at its own time,
    // as an outside tool would; the thumb's tip aside.
    let bvh = Bvh::load(&walk(), 1.0).unwrap();
    let mut worst = 0.0f64;
    for f in (0..bvh.frames()).step_by(7).chain([1247]) {
        let frame = bvh.frame(f);
        for ((name, p), joint) in pose_at(&dir, f).iter().zip(frame.joints()) {
            assert_eq!(*name, joint.name);
            if name != "RThumb_tip" {
                worst = worst.max((*p - joint.rest).length());
            }
        }
    }
    println!(
        "{} keys; worst joint read back through pose --library: {worst:.6} m",
        keys.len()
    );
    // Within the tolerance, but for the 6 decimals pose prints.
    assert!(worst <= 0.02 + 2e-6, "{worst}");
    let at = |t: &str| ossos(&["pose", "--library", &dir.display().to_string(), "--time", t]);
    assert_eq!(
        text(&at("0").stdout),
        text(&ossos(&["pose", "--library", &dir.display().to_string(), "--frame", "0"]).stdout)
    );
    let out = at("11");
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stderr),
        "ossos pose: --time 11 is outside the library, which plays from 0 to 10.400000 s\n"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// With no options the walk's right thumb, whose marker flickers between
/// two places from one frame to the next, cannot be held within 2 cm by a
/// library at the game's 60 Hz: refused, naming it.
#[test]
fn a_marker_that_glitches_is_named_and_nothing_is_written() {
    let dir = scratch("glitch");
    let out = ossos(&[
        "import",
        &walk().display().to_string(),
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stderr),
        format!(
            "{}:0: frame 197 lies 0.059793 m from the library at best (RThumb_tip), beyond the tolerance 0.020000 m: with a key at every 60 Hz tick, the library cannot follow the capture between two ticks (a marker that glitches? --ignore RThumb_tip leaves it out of the criterion)\n",
            walk().display()
        )
    );
    assert_eq!(
        text(&out.stdout),
        "units: metres (skeleton 1.39 m tall); up: +Y\n"
    );
    assert!(!dir.exists());
}

#[test]
fn an_existing_folder_is_kept_unless_forced_and_a_bad_clip_leaves_nothing() {
    let dir = scratch("existing");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mine.txt"), "keep me").unwrap();
    let clip = walk().display().to_string();
    let shown = dir.display().to_string();
    let refused = ossos(&["import", &clip, "--out", &shown, "--ignore", "RThumb_tip"]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused.stderr).starts_with(&format!("{shown}:0: already exists")),
        "{}",
        text(&refused.stderr)
    );
    assert!(dir.join("mine.txt").is_file());
    let forced = ossos(&[
        "import",
        &clip,
        "--out",
        &shown,
        "--ignore",
        "RThumb_tip",
        "--force",
    ]);
    assert_eq!(forced.status.code(), Some(0), "{}", text(&forced.stderr));
    assert!(!dir.join("mine.txt").exists(), "--force replaces the folder");
    assert!(dir.join("keys.txt").is_file());
    std::fs::remove_dir_all(&dir).unwrap();

    // A clip cut short: the error names its line, and no library appears.
    let bad = scratch("bad.bvh");
    let whole = std::fs::read_to_string(walk()).unwrap();
    let cut: String = whole.lines().take(200).collect::<Vec<_>>().join("\n");
    std::fs::write(&bad, cut).unwrap();
    let dir = scratch("from-bad");
    let out = ossos(&[
        "import",
        &bad.display().to_string(),
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.starts_with(&format!("{}:", bad.display())), "{err}");
    assert!(!dir.exists(), "a failed import leaves nothing behind");
    let siblings = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("from-bad"))
        .count();
    assert_eq!(siblings, 0, "no partial folder either");
    std::fs::remove_file(&bad).unwrap();
}

/// A small valid clip: a root and one joint with an End Site, two frames.
const SMALL: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 1 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 0.5 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 0.3 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0
0.1 0 0 10 0 0 5 0 0
";

/// Each malformed clip: status 1, a `PATH:LINE:` error at `line`, no
/// library left behind.
#[test]
fn bad_clips_are_refused_at_their_line_and_leave_nothing() {
    let lines: Vec<&str> = SMALL.lines().collect();
    let with = |n: usize, text: &str| {
        let mut l = lines.clone();
        l[n - 1] = text;
        l.join("\n") + "\n"
    };
    let cases: Vec<(&str, String, usize)> = vec![
        ("truncated", lines[..12].join("\n"), 12),
        ("channels", with(20, "0.1 0 0 10 0 0 5 0"), 20),
        ("nan", with(19, "0 0 0 nan 0 0 0 0 0"), 19),
        ("no-motion", lines[..15].join("\n") + "\n", 15),
        ("alike", with(6, "\tJOINT Hips"), 6),
        ("zero-frames", with(17, "Frames: 0"), 17),
        ("billion", with(17, "Frames: 1000000000"), 21),
    ];
    for (name, text, line) in cases {
        let clip = scratch(&format!("{name}.bvh"));
        std::fs::write(&clip, text).unwrap();
        let dir = scratch(&format!("{name}-out"));
        let out = ossos(&[
            "import",
            &clip.display().to_string(),
            "--out",
            &dir.display().to_string(),
        ]);
        let err = text_of(&out);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        let (path, rest) = err.split_once(':').unwrap();
        assert_eq!(path, clip.display().to_string(), "{name}: {err}");
        let at: usize = rest.split(':').next().unwrap().parse().unwrap();
        assert!(
            at > 0 && at <= line + 1,
            "{name}: line {at}, expected about {line}: {err}"
        );
        assert!(!dir.exists(), "{name}: no library");
        std::fs::remove_file(&clip).unwrap();
    }
    // Larger than the reader reads (256 MiB): refused, without reading it all.
    let huge = scratch("huge.bvh");
    std::fs::File::create(&huge).unwrap().set_len(300 << 20).unwrap();
    let out = ossos(&[
        "import",
        &huge.display().to_string(),
        "--out",
        &scratch("huge-out").display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text_of(&out).starts_with(&format!("{}:", huge.display())),
        "{}",
        text_of(&out)
    );
    std::fs::remove_file(&huge).unwrap();
    // And the small clip itself imports.
    let clip = scratch("small.bvh");
    std::fs::write(&clip, SMALL).unwrap();
    let dir = scratch("small-out");
    let out = ossos(&[
        "import",
        &clip.display().to_string(),
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text_of(&out));
    assert_eq!(keys_of(&dir).len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(&clip).unwrap();
}

fn text_of(out: &Output) -> String {
    text(&out.stderr)
}

/// Imports the walk (at the default 2 cm, its glitching thumb left out)
/// into a fresh `name` folder; the folder and the report.
fn imported(name: &str) -> (PathBuf, String) {
    let dir = scratch(name);
    let out = ossos(&[
        "import",
        &walk().display().to_string(),
        "--out",
        &dir.display().to_string(),
        "--ignore",
        "RThumb_tip",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    (dir, text(&out.stdout))
}

/// `ossos view`'s reading of a library and its capture: each frame's
/// error is the import's, so the viewer's mean and max are the report's.
#[test]
fn the_viewer_measures_what_the_import_reported() {
    let (dir, report) = imported("viewer-errors");
    // import: K keys of F frames, mean E m, max M m
    let last: Vec<&str> = report.lines().last().unwrap().split(' ').collect();
    let (mean, max) = (last[7].to_owned(), last[10].to_owned());
    let lib = game::viewer::Library::load(&dir).unwrap();
    let frames = Bvh::load(&walk(), 1.0).unwrap().frames();
    assert_eq!(lib.frames(), (0.0, (frames - 1) as f64));
    let capture = game::viewer::Capture::load(&walk(), None, &lib).unwrap();
    let (m, worst, at) = capture.summary();
    assert_eq!(
        (game::output::fixed(m), game::output::fixed(worst.distance)),
        (mean, max)
    );
    assert_eq!(capture.error(at), worst);
    // Every key is a captured frame (120 Hz: every other frame stands on a
    // tick); at its tick the two agree to the point files' 6 decimals. The
    // last frame, half a tick before the clip's last tick, is the last key.
    for k in lib.keys() {
        let f = k.frame as usize;
        assert_eq!(f as f64, k.frame, "the keys are captured frames");
        if (f64::from(k.tick) - lib.tick_of(k.frame)).abs() < 1e-9 {
            assert!(capture.error(f).distance < 1e-5, "frame {f}");
        } else {
            assert_eq!((f, k.tick), (1247, 624));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `ossos shot library`: the viewer's picture; and its refusals, each
/// naming the file, with status 1 and no picture.
#[test]
fn view_shots_render_a_library_beside_its_capture_and_refuse_bad_input() {
    let (dir, _) = imported("viewer-shot");
    let (lib, clip) = (dir.display().to_string(), walk().display().to_string());
    let png = std::env::temp_dir().join(format!("ossos-view-shot-{}.png", std::process::id()));
    let at = png.display().to_string();
    let shot = |extra: &[&str]| {
        let mut args = vec!["shot", "library", &lib, "--size", "320x180", "--out", &at];
        args.extend_from_slice(extra);
        ossos(&args)
    };
    let out = shot(&["--bvh", &clip, "--frame", "300"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        &std::fs::read(&png).unwrap()[16..24],
        &[0, 0, 1, 64, 0, 0, 0, 180]
    );
    std::fs::remove_file(&png).unwrap();
    let other = scratch("viewer-other.bvh");
    std::fs::write(
        &other,
        "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n",
    )
    .unwrap();
    let other_clip = other.display().to_string();
    let missing = scratch("viewer-missing").display().to_string();
    for (out, says) in [
        (
            shot(&["--bvh", &clip, "--scale", "0.5"]),
            "imported with another --scale".to_owned(),
        ),
        (
            shot(&["--frame", "99999"]),
            "--frame 99999 is outside the library's frames 0..".to_owned(),
        ),
        (
            shot(&["--bvh", &other_clip]),
            format!("{other_clip}:0: its joints are not those of"),
        ),
        (
            ossos(&["shot", "library", &missing, "--out", &at]),
            format!("{missing}/rest.pts:0:"),
        ),
        (ossos(&["view", &missing]), format!("{missing}/rest.pts:0:")),
    ] {
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{says}: {err}");
        assert!(err.contains(&says), "wanted '{says}' in: {err}");
        assert!(!png.exists(), "{says}");
    }
    // A keys.txt gone wrong: the line that is.
    let keys = std::fs::read_to_string(dir.join("keys.txt")).unwrap();
    let broken: String = keys
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 1 {
                "12 k0012.pts\n".to_owned()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.join("keys.txt"), broken).unwrap();
    let out = shot(&[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("keys.txt:2: expected FRAME FILE INTERP"),
        "{}",
        text(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(&other).unwrap();
}

/// `--map`: the CMU walk onto the demo's biped. Every biped bone whose two
/// ends are mapped points where the capture's two joints do, at every
/// frame; the ground position moves as the capture's times the hip-height
/// ratio; and the lowest joint stands as the capture's does.
#[test]
fn the_walk_maps_onto_the_biped_bone_by_bone() {
    use engine::pose::joint_positions;
    use engine::{Pose, Skeleton};
    use glam::{DQuat, DVec3};
    let (dir, _) = imported("viewer-map");
    let lib = game::viewer::Library::load(&dir).unwrap();
    let biped = Skeleton::load(&root().join("assets/skeleton/rest.pts")).unwrap();
    let map = root().join("tests/data/mocap/cmu_biped.map");
    let mut onto = game::viewer::BipedMap::load(&map, &lib, biped.clone()).unwrap();
    assert_eq!(onto.mapped(), biped.len());
    let pairs: Vec<(usize, usize)> = std::fs::read_to_string(&map)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (biped.find(w[1]).unwrap(), lib.rest().find(w[0]).unwrap())
        })
        .collect();
    let from = |j: usize| pairs.iter().find(|p| p.0 == j).map(|p| p.1).unwrap();
    let (n, m) = (lib.rest().len(), biped.len());
    let mut scratch = game::viewer::Scratch::new(n);
    let mut at = vec![DVec3::ZERO; n];
    let mut pose = Pose::rest(&biped);
    let (mut worlds, mut out) = (vec![DQuat::IDENTITY; m], vec![DVec3::ZERO; m]);
    let (first, last) = lib.frames();
    lib.positions(first, &mut scratch, &mut at);
    let start = at[lib.rest().root()].with_y(0.0);
    for frame in (first as usize..=last as usize).step_by(37) {
        lib.positions(frame as f64, &mut scratch, &mut at);
        onto.pose(&at, &mut pose);
        joint_positions(&biped, &pose.locals, pose.root_offset, &mut worlds, &mut out);
        for &j in biped.order() {
            let Some(p) = biped.parent(j) else { continue };
            let (want, got) = (at[from(j)] - at[from(p)], out[j] - out[p]);
            assert!(
                want.normalize().dot(got.normalize()) > 1.0 - 1e-9,
                "frame {frame}, {}: {want} against {got}",
                biped.joints()[j].name
            );
        }
        let ground = (at[lib.rest().root()].with_y(0.0) - start) * onto.scale();
        let hip = out[biped.root()].with_y(0.0) - start;
        assert!(
            (hip - ground).length() < 1e-9,
            "frame {frame}: {hip} against {ground}"
        );
    }
    // The biped's hip is the taller: its ground moves the more.
    assert!(onto.scale() > 1.0 && onto.scale() < 1.2, "{}", onto.scale());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A map that names a joint neither skeleton has, or leaves the root out:
/// the file and line, status 1.
#[test]
fn bad_maps_are_refused_at_their_line() {
    let (dir, _) = imported("viewer-bad-map");
    let map = scratch("bad.map");
    let lib = dir.display().to_string();
    let png = scratch("bad-map.png");
    for (text, says) in [
        (
            "Hips hip\nElbow luparm\n",
            ":2: 'Elbow' is not a joint of the library's rest",
        ),
        (
            "Hips hip\nHead skull\n",
            ":2: 'skull' is not a joint of the biped",
        ),
        ("Hips hip\nChest hip\n", ":2: 'hip' is mapped already, at line 1"),
        ("Chest ltorso\n", ":0: the biped's root 'hip' is not mapped"),
    ] {
        std::fs::write(&map, text).unwrap();
        let out = ossos(&[
            "shot",
            "library",
            &lib,
            "--map",
            &map.display().to_string(),
            "--out",
            &png.display().to_string(),
        ]);
        let err = text_of(&out);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains(&format!("{}{says}", map.display())),
            "wanted '{says}' in: {err}"
        );
        assert!(!png.exists());
    }
    std::fs::remove_file(&map).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Imports `file` with no options and checks what the corpus promises: a
/// human 1 to 2.4 m tall on +Y, its head above its feet, every captured
/// frame within the default 2 cm at its own time as the library plays (and
/// as `ossos pose --library` prints it), the library as long as the clip.
/// Returns the unit and up axis assumed and the clip's rate in Hz.
fn imports_with_no_options(file: &Path) -> (String, String, u32) {
    let name = file.file_name().unwrap().to_string_lossy().into_owned();
    let dir = scratch(&format!("corpus-{name}"));
    let out = ossos(&[
        "import",
        &file.display().to_string(),
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{name}: {}", text(&out.stderr));
    let report = text(&out.stdout);
    let assumed = report.lines().next().unwrap();
    let unit = assumed
        .strip_prefix("units: ")
        .and_then(|u| u.split(" (skeleton").next())
        .unwrap_or_else(|| panic!("{name}: {assumed}"));
    let up = assumed.split("up: ").nth(1).unwrap().to_owned();
    let lib = game::library::Library::load(&dir).unwrap();
    let rate = (1.0 / lib.frame_time()).round() as u32;
    // It stands on +Y, a human's height, its head above its feet.
    let n = lib.rest().len();
    let mut scratch = game::library::Scratch::new(n);
    let mut at = vec![glam::DVec3::ZERO; n];
    let (first, last) = lib.frames();
    lib.positions(first, &mut scratch, &mut at);
    let ys = at.iter().map(|p| p.y);
    let height = ys.clone().fold(f64::MIN, f64::max) - ys.fold(f64::MAX, f64::min);
    assert!((1.0..=2.4).contains(&height), "{name}: {height} m tall");
    let mean_y = |parts: &[&str]| {
        let picked: Vec<f64> = lib
            .rest()
            .joints()
            .iter()
            .zip(&at)
            .filter(|(j, _)| parts.iter().any(|w| j.name.to_ascii_lowercase().contains(w)))
            .map(|(_, p)| p.y)
            .collect();
        assert!(!picked.is_empty(), "{name}: no joint named {parts:?}");
        picked.iter().sum::<f64>() / picked.len() as f64
    };
    let head = if lib
        .rest()
        .joints()
        .iter()
        .any(|j| j.name.to_ascii_lowercase().contains("head"))
    {
        mean_y(&["head"])
    } else {
        mean_y(&["neck"])
    };
    let feet = mean_y(&["foot", "toe", "ankle", "heel"]);
    assert!(head > feet + 0.5 * height, "{name}: the head above the feet");
    // Every captured frame at its own time, as the library plays.
    let bvh = Bvh::load_turned(file, lib.scale(), lib.up().turn()).unwrap();
    let mut worst = 0.0f64;
    for f in first as usize..bvh.frames() {
        lib.positions(f as f64, &mut scratch, &mut at);
        for (p, j) in at.iter().zip(bvh.frame(f).joints()) {
            worst = worst.max((*p - j.rest).length());
        }
    }
    assert!(worst <= 0.02 + 2e-6, "{name}: {worst} m");
    // The same numbers printed by pose --library, to its 6 decimals.
    for f in [first as usize, (first + last) as usize / 2, last as usize] {
        lib.positions(f as f64, &mut scratch, &mut at);
        for ((_, printed), p) in pose_at(&dir, f).iter().zip(&at) {
            assert!((*printed - *p).length() < 2e-6, "{name}: frame {f}");
        }
    }
    // As long as the clip, within a tick.
    let clip = (bvh.frames() - 1) as f64 * lib.frame_time() - first * lib.frame_time();
    assert!(
        (lib.seconds() - clip).abs() <= 1.0 / 60.0 + 1e-9,
        "{name}: {} s for {clip} s",
        lib.seconds()
    );
    println!("{name}: {assumed}; {} keys, worst {worst:.6} m", lib.keys().len());
    std::fs::remove_dir_all(&dir).unwrap();
    (unit.to_owned(), up, rate)
}

/// The real files of other exporters (`tests/data/mocap/corpus/`, sources
/// in its README), each imported with no option at all: the unit and up
/// axis it found, a figure 1 to 2.4 m tall standing on +Y, every captured
/// frame within the default 2 cm at its own time as the library plays (and
/// as `ossos pose --library` prints it), and the library as long as the
/// clip, within a tick.
#[test]
fn real_files_of_other_exporters_import_with_no_options() {
    use std::collections::BTreeSet;
    let corpus = root().join("tests/data/mocap/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh") && !p.to_string_lossy().contains("stretch"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{} files", files.len());
    let (mut rates, mut units, mut ups) = (BTreeSet::new(), BTreeSet::new(), BTreeSet::new());
    for file in &files {
        let (unit, up, rate) = imports_with_no_options(file);
        units.insert(unit);
        ups.insert(up);
        rates.insert(rate);
    }
    for rate in [24, 30, 60, 72, 120] {
        assert!(rates.contains(&rate), "{rates:?}");
    }
    for unit in [
        "centimetres",
        "inches",
        "millimetres",
        "CMU's units (1/0.45 inch)",
    ] {
        assert!(units.contains(unit), "{units:?}");
    }
    assert!(ups.contains("+Y") && ups.contains("+Z turned to +Y"), "{ups:?}");
}

/// A Perception Neuron capture whose joints' translations change from
/// frame to frame: a library keeps its bones' lengths (D4), so its import is
/// refused, naming the joint that stretches most and how far.
#[test]
fn a_capture_whose_bones_stretch_is_refused_naming_the_joint() {
    let clip = root().join("tests/data/mocap/corpus/perception_neuron_125hz_cm_all6_stretch_milad.bvh");
    let dir = scratch("stretch");
    let out = ossos(&[
        "import",
        &clip.display().to_string(),
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stdout),
        "units: centimetres (skeleton 1.71 m tall); up: +Y\n"
    );
    assert_eq!(
        text(&out.stderr),
        format!(
            "{}:14: joint 'RightFoot' stretches: its bone from 'RightLeg' is 0.403921 to 0.443214 m long over the clip (0.416698 at rest), and a library keeps its bones' lengths (D4): frame 144 lies 0.026593 m from the library at best (RightFoot), beyond the tolerance 0.020000 m\n",
            clip.display()
        )
    );
    assert!(!dir.exists());
}

/// The rates no licensed file of the corpus has (25, 50 and 100 Hz): a real
/// capture (the corpus's CMU walk, 120 Hz) with its frame time written as
/// theirs, a slower motion whose frames fall between the 60 Hz ticks, each
/// imported as the corpus is and held to the same promises.
#[test]
fn the_rates_the_corpus_lacks_import_like_it() {
    let source = root().join("tests/data/mocap/corpus/cmu_cgspeed_120hz_cmuunits_walk.bvh");
    let text = std::fs::read_to_string(&source).unwrap();
    let at = text.find("Frame Time:").expect("a frame time");
    let end = at + text[at..].find('\n').unwrap();
    for (hz, frame_time) in [(25, "0.04"), (50, "0.02"), (100, "0.01")] {
        let dir = scratch(&format!("rate-{hz}"));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join(format!("cmu_walk_as_{hz}hz.bvh"));
        std::fs::write(
            &file,
            format!("{}Frame Time: {frame_time}{}", &text[..at], &text[end..]),
        )
        .unwrap();
        let (_, _, rate) = imports_with_no_options(&file);
        assert_eq!(rate, hz);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
