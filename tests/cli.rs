//! The `ossos` command line as outside tools see it (technique.md part 3):
//! exact output, `PATH:LINE: message` errors, exit status 1, no panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/points")
        .join(rel)
}

fn model(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/models")
        .join(rel)
}

fn table(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/tables")
        .join(rel)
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

/// Runs `ossos check FILE` on a malformed file and checks the contract:
/// status 1, a first stderr line `FILE:LINE: ...` containing `needle`, no
/// panic, nothing on stdout.
fn rejects(rel: &str, line: usize, needle: &str) {
    rejects_path(data(rel), line, needle);
}

fn rejects_path(path: PathBuf, line: usize, needle: &str) {
    let rel = path.display().to_string();
    let rel = rel.as_str();
    let shown = path.display().to_string();
    let out = ossos(&["check", &shown]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{rel}: {err}");
    assert!(!err.contains("panicked"), "{rel}: {err}");
    assert!(out.stdout.is_empty(), "{rel}: {}", text(&out.stdout));
    let first = err.lines().next().unwrap_or_default();
    let prefix = format!("{shown}:{line}: ");
    assert!(
        first.starts_with(&prefix),
        "{rel}: expected `{prefix}...`, got `{first}`"
    );
    assert!(first.contains(needle), "{rel}: `{first}` lacks `{needle}`");
}

macro_rules! malformed {
    ($($test:ident: $file:literal at $line:literal says $needle:literal;)*) => {$(
        #[test]
        fn $test() {
            rejects($file, $line, $needle);
        }
    )*};
}

malformed! {
    nan_is_a_bad_number: "bad/nan.pts" at 3 says "bad number 'nan' for Y";
    infinity_is_a_bad_number: "bad/infinity.pts" at 2 says "bad number '-inf' for Z";
    words_are_bad_numbers: "bad/not_a_number.pts" at 2 says "bad number 'half' for Y";
    four_fields_are_too_few: "bad/field_count.pts" at 2 says "expected 5 fields";
    dots_make_a_bad_name: "bad/bad_name.pts" at 2 says "bad joint name 'left.knee'";
    bad_parent_names_are_named: "bad/bad_parent_name.pts" at 2 says "bad parent name 'hip!'";
    duplicates_point_at_the_second: "bad/duplicate_name.pts" at 4 says "duplicate joint name 'knee' (first defined at line 2)";
    unknown_parents_are_named: "bad/unknown_parent.pts" at 2 says "unknown parent 'thigh' of joint 'knee'";
    cycles_are_listed: "bad/cycle.pts" at 2 says "cycle in the hierarchy: thigh -> knee -> shin -> thigh";
    no_root_is_an_error: "bad/no_root.pts" at 1 says "no root joint";
    two_roots_are_an_error: "bad/two_roots.pts" at 3 says "two roots: 'hip' (line 1) and 'head'";
    zero_length_bones_are_refused: "bad/zero_length_bone.pts" at 3 says "zero-length bone from 'knee' to 'shin'";
    a_file_without_joints_is_refused: "bad/no_joints.pts" at 0 says "no joints";
    bytes_that_are_not_utf8_are_refused: "bad/not_utf8.pts" at 2 says "not valid UTF-8";
    a_pose_with_another_parent_names_the_joint: "pose_mismatch/parent_differs.pts" at 3 says "joint 'foot' has parent 'hip' here but 'knee'";
    a_pose_missing_a_joint_names_it: "pose_mismatch/missing_joint.pts" at 2 says "joint 'foot' of the reference skeleton";
    a_pose_with_an_extra_joint_names_it: "pose_mismatch/extra_joint.pts" at 4 says "joint 'toe' is not in the reference skeleton";
}

macro_rules! malformed_model {
    ($($test:ident: $file:literal reports $shown:literal at $line:literal says $needle:literal;)*) => {$(
        #[test]
        fn $test() {
            let out = ossos(&["check", &model($file).display().to_string()]);
            let err = text(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{err}");
            assert!(!err.contains("panicked"), "{err}");
            let prefix = format!("{}:{}: ", model($shown).display(), $line);
            assert!(err.starts_with(&prefix), "expected `{prefix}...`, got `{err}`");
            assert!(err.contains($needle), "`{err}` lacks `{}`", $needle);
        }
    )*};
}

malformed_model! {
    a_part_for_an_unknown_joint_is_named: "unknown_joint.obj" reports "unknown_joint.obj" at 8 says "part 'elbow' names no joint";
    a_missing_material_library_is_named: "missing_mtl.obj" reports "missing_mtl.obj" at 1 says "cannot read material library 'nothere.mtl'";
    a_two_number_colour_is_refused_not_panicked_on: "bad_kd.obj" reports "bad_kd.mtl" at 2 says "bad 'Kd': expected 3 numbers, found 2";
    a_negative_index_out_of_range_is_refused: "negative_index.obj" reports "negative_index.obj" at 8 says "index -9 is out of range";
    a_face_index_out_of_range_is_refused: "index_out_of_range.obj" reports "index_out_of_range.obj" at 8 says "index 4 is out of range";
    an_object_without_faces_is_refused: "no_faces.obj" reports "no_faces.obj" at 5 says "object 'knee' has no faces";
    attribute_arrays_of_the_wrong_length_are_refused: "mixed_normals.obj" reports "mixed_normals.obj" at 6 says "6 normal numbers for 3 vertices";
}

#[test]
fn a_model_without_normals_loads_with_computed_ones() {
    let out = ossos(&["check", &model("no_normals.obj").display().to_string()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn a_table_row_naming_a_missing_pose_is_refused() {
    rejects_path(table("missing_pose/table.toml"), 10, "pose 'down' has no file");
}

#[test]
fn a_table_with_a_bad_value_is_refused() {
    rejects_path(table("bad_toml/table.toml"), 5, "invalid type");
}

#[test]
fn check_reports_every_bad_file_of_a_folder() {
    let dir = data("bad");
    let out = ossos(&["check", &dir.display().to_string()]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let files = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(err.lines().count(), files, "{err}");
}

#[test]
fn check_accepts_a_good_folder() {
    let out = ossos(&["check", &data("paper").display().to_string()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "ok: 2 files checked\n");
}

#[test]
fn check_refuses_missing_and_unknown_files() {
    let out = ossos(&["check", "no/such/file.pts"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).starts_with("no/such/file.pts:0: cannot read"));
    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let out = ossos(&["check", &readme.display().to_string()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains(":0: not a file ossos checks"));
}

/// technique.md part 4: the key frames of the paper's example.
#[test]
fn transition_prints_the_worked_example() {
    let (rest, b) = (data("paper/rest.pts"), data("paper/b.pts"));
    let out = ossos(&[
        "transition",
        "--rest",
        &rest.display().to_string(),
        "--from",
        &rest.display().to_string(),
        "--to",
        &b.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout),
        "j1 0.000000 1.000000 0.000000 0.000000\n\
         j2 1.570796 0.000000 0.000000 -1.000000\n\
         j3 1.570796 1.000000 0.000000 0.000000\n"
    );
}

/// technique.md part 4: the paper's example half-way, by D4.
#[test]
fn pose_prints_the_worked_example_half_way() {
    let (rest, b) = (data("paper/rest.pts"), data("paper/b.pts"));
    let out = ossos(&[
        "pose",
        "--rest",
        &rest.display().to_string(),
        "--to",
        &b.display().to_string(),
        "--t",
        "0.5",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout),
        "j1 0.000000 0.000000 0.000000\n\
         j2 0.707107 0.707107 0.000000\n\
         j3 1.207107 1.207107 0.707107\n"
    );
}

#[test]
fn pose_defaults_to_the_end_and_from_the_rest() {
    let (rest, b) = (data("paper/rest.pts"), data("paper/b.pts"));
    let (rest, b) = (rest.display().to_string(), b.display().to_string());
    let end = ossos(&["pose", "--rest", &rest, "--to", &b]);
    assert_eq!(
        text(&end.stdout),
        "j1 0.000000 0.000000 0.000000\nj2 1.000000 0.000000 0.000000\nj3 1.000000 0.000000 1.000000\n"
    );
    let back = ossos(&["pose", "--rest", &rest, "--from", &b, "--to", &rest, "--t", "0"]);
    assert_eq!(text(&back.stdout), text(&end.stdout));
}

#[test]
fn pose_and_transition_report_bad_files_with_path_and_line() {
    let rest = data("paper/rest.pts").display().to_string();
    let bad = data("bad/nan.pts").display().to_string();
    let mismatch = data("pose_mismatch/rest.pts").display().to_string();
    for args in [
        vec!["pose", "--rest", &bad, "--to", &rest],
        vec!["pose", "--rest", &rest, "--to", &mismatch],
        vec!["transition", "--rest", &rest, "--from", &rest, "--to", &bad],
    ] {
        let out = ossos(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
        let (path, rest_of_line) = err.split_once(':').unwrap();
        assert!(path.ends_with(".pts"), "{err}");
        let line = rest_of_line.split(':').next().unwrap();
        assert!(line.parse::<usize>().is_ok(), "{err}");
    }
}

#[test]
fn bad_arguments_exit_with_status_1() {
    let rest = data("paper/rest.pts").display().to_string();
    for args in [
        vec!["pose", "--rest", &rest, "--to", &rest, "--t", "1.5"],
        vec!["pose", "--rest", &rest],
        vec!["transition", "--rest", &rest, "--to", &rest],
        vec!["check"],
        vec!["frobnicate"],
    ] {
        let out = ossos(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(!text(&out.stderr).is_empty());
    }
}

#[test]
fn help_lists_the_commands() {
    let out = ossos(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out.stdout);
    for cmd in [
        "check",
        "transition",
        "pose",
        "play",
        "replay",
        "shot",
        "view",
        "import",
        "feet",
        "author",
    ] {
        assert!(help.contains(cmd), "{help}");
    }
    assert!(
        help.contains("With no command, `ossos` opens the demo window"),
        "{help}"
    );
}

#[test]
fn a_mistyped_command_or_option_gets_a_suggestion_and_status_1() {
    let out = ossos(&["plya"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("unrecognized subcommand 'plya'"), "{err}");
    assert!(err.contains("'play'"), "a suggestion of play: {err}");
    let out = ossos(&["import", "clip.bvh", "--out", "lib", "--tolerence", "0.01"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("a similar argument exists: '--tolerance'"), "{err}");
}

/// The demo's walk cycle, as point files.
fn walk() -> (String, Vec<String>) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/skeleton");
    let file = |n: &str| dir.join(format!("{n}.pts")).display().to_string();
    (
        file("rest"),
        ["walk_contact_l", "walk_pass_l", "walk_contact_r", "walk_pass_r"]
            .iter()
            .map(|n| file(n))
            .collect(),
    )
}

fn through(rest: &str, poses: &[String], t: &str, extra: &[&str]) -> Output {
    let mut args = vec!["pose", "--rest", rest, "--through"];
    args.extend(poses.iter().map(String::as_str));
    args.extend(["--t", t]);
    args.extend(extra);
    ossos(&args)
}

#[test]
fn pose_through_linear_is_the_two_pose_form_to_the_last_digit() {
    let (rest, poses) = walk();
    for (t, i, f) in [
        ("0", 0, "0"),
        ("0.25", 0, "0.25"),
        ("1.5", 1, "0.5"),
        ("2.75", 2, "0.75"),
        ("3", 2, "1"),
    ] {
        let along = through(&rest, &poses[..4], t, &["--interp", "linear"]);
        let two = ossos(&[
            "pose",
            "--rest",
            &rest,
            "--from",
            &poses[i],
            "--to",
            &poses[i + 1],
            "--t",
            f,
        ]);
        assert_eq!(along.status.code(), Some(0), "{}", text(&along.stderr));
        assert_eq!(text(&along.stdout), text(&two.stdout), "T = {t}");
    }
    // Closed: the fourth segment goes back to the first pose.
    let along = through(&rest, &poses, "3.5", &["--cycle"]);
    let two = ossos(&[
        "pose", "--rest", &rest, "--from", &poses[3], "--to", &poses[0], "--t", "0.5",
    ]);
    assert_eq!(text(&along.stdout), text(&two.stdout));
}

#[test]
fn pose_through_smooth_passes_through_every_pose_and_bends_between() {
    let (rest, poses) = walk();
    let ticks = ["--ticks", "8", "7", "8", "7"];
    for (t, pose) in [("0", 0), ("1", 1), ("2", 2), ("3", 3), ("4", 0)] {
        let mut extra = vec!["--interp", "smooth", "--cycle"];
        extra.extend(ticks);
        let smooth = through(&rest, &poses, t, &extra);
        let exact = ossos(&["pose", "--rest", &rest, "--to", &poses[pose]]);
        assert_eq!(smooth.status.code(), Some(0), "{}", text(&smooth.stderr));
        assert_eq!(text(&smooth.stdout), text(&exact.stdout), "T = {t}");
    }
    let mut extra = vec!["--interp", "smooth", "--cycle"];
    extra.extend(ticks);
    let smooth = through(&rest, &poses, "1.5", &extra);
    let linear = through(&rest, &poses, "1.5", &["--cycle"]);
    assert_eq!(
        text(&smooth.stdout).lines().count(),
        text(&linear.stdout).lines().count()
    );
    assert_ne!(
        text(&smooth.stdout),
        text(&linear.stdout),
        "smooth in-betweens differ from linear ones"
    );
}

#[test]
fn pose_through_refuses_bad_times_counts_and_mixtures() {
    let (rest, poses) = walk();
    for (t, extra, needle) in [
        ("3.5", vec![], "outside [0, 3]"),
        ("-0.1", vec![], "outside [0, 3]"),
        ("4.5", vec!["--cycle"], "outside [0, 4]"),
        (
            "1",
            vec!["--ticks", "8", "7"],
            "--ticks gives 2 divisors for 3 segments",
        ),
    ] {
        let out = through(&rest, &poses, t, &extra);
        assert_eq!(out.status.code(), Some(1), "{t} {extra:?}");
        assert!(text(&out.stderr).contains(needle), "{}", text(&out.stderr));
        assert!(out.stdout.is_empty());
    }
    let one = through(&rest, &poses[..1], "0", &[]);
    assert_eq!(one.status.code(), Some(1));
    assert!(
        text(&one.stderr).contains("at least two poses"),
        "{}",
        text(&one.stderr)
    );
    let mixed = ossos(&["pose", "--rest", &rest, "--to", &poses[0], "--cycle"]);
    assert_eq!(mixed.status.code(), Some(1));
    let no_t = ossos(&["pose", "--rest", &rest, "--through", &poses[0], &poses[1]]);
    assert_eq!(no_t.status.code(), Some(1));
    assert!(text(&no_t.stderr).contains("--t"), "{}", text(&no_t.stderr));
}

/// `ossos bout`: the contract's last line, the same bout for the same seed,
/// the masher beaten and the scripted player winning on seed 1, and a body
/// no sparring character has refused with status 1.
#[test]
fn bout_prints_its_last_line_and_is_deterministic() {
    let masher = ossos(&["bout", "--seed", "1", "--player", "masher"]);
    assert_eq!(masher.status.code(), Some(0), "{}", text(&masher.stderr));
    let out = text(&masher.stdout);
    assert_eq!(
        out.lines().last(),
        Some("bout: player 0 - 3 giant, opponent"),
        "{out}"
    );
    let again = ossos(&["bout", "--seed", "1", "--player", "masher"]);
    assert_eq!(again.stdout, masher.stdout);
    let scripted = ossos(&[
        "bout",
        "--seed",
        "1",
        "--player",
        "autopilot",
        "--against",
        "robot",
    ]);
    let out = text(&scripted.stdout);
    let last = out.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("bout: player 3 - ") && last.ends_with(" robot, player"),
        "{out}"
    );
    let bad = ossos(&["bout", "--seed", "1", "--player", "idle", "--against", "dragon"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(bad.stdout.is_empty());
    assert!(
        text(&bad.stderr)
            .contains("no sparring character of body 'dragon': the arena's are dwarf, giant, knight, robot"),
        "{}",
        text(&bad.stderr)
    );
}
