//! Hostile input: one test per class of fault a user can hit, each with a
//! file made for it (`tests/data/hostile/`, or made here in a temporary
//! folder): pipes, devices and oversized files refused at once; the same
//! text rules for every format; errors at the line of the file that names a
//! missing one; hidden characters escaped; the fields' own range messages;
//! `ossos check`'s warnings; a recording that survives a kill.
//!
//! No test here waits on a pipe: each `ossos` run is killed after a few
//! seconds if it has not finished, and the pipe tests fail if it had to be.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn hostile(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/hostile")
        .join(rel)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A fresh temporary folder for test `name`.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ossos-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `ossos` with `args` (and `OSSOS_ASSETS` when given), killed after
/// `limit`; `None` when it had to be killed.
fn run_for(args: &[&str], assets: Option<&Path>, limit: Duration) -> Option<Output> {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ossos"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    if let Some(a) = assets {
        cmd.env("OSSOS_ASSETS", a);
    }
    let mut child = cmd.spawn().expect("the ossos binary runs");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Some(child.wait_with_output().unwrap())
}

fn ossos(args: &[&str]) -> Output {
    run_for(args, None, Duration::from_secs(60)).expect("ossos finishes")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `ossos check PATH` fails with status 1 and exactly `message` on stderr.
fn check_fails(path: &Path, message: &str) {
    let out = ossos(&["check", &path.display().to_string()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(stderr(&out).trim_end(), message);
}

fn shown(p: &Path) -> String {
    p.display().to_string()
}

#[cfg(unix)]
#[test]
fn a_pipe_a_device_or_a_folder_is_refused_at_once() {
    let dir = scratch("pipe");
    let fifo = dir.join("pose.pts");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    // A pipe met in a folder walk, and named alone: refused within a
    // second, never opened (opening it would block).
    for target in [&dir, &fifo] {
        let out = run_for(&["check", &shown(target)], None, Duration::from_secs(1))
            .unwrap_or_else(|| panic!("`ossos check {}` hung on a pipe", target.display()));
        assert_eq!(out.status.code(), Some(1));
        assert_eq!(
            stderr(&out).trim_end(),
            format!("{}:0: not a regular file: a named pipe", shown(&fifo))
        );
    }
    // Links to /dev/zero as a point file and as a replay: refused, not read
    // until memory runs out.
    for name in ["zero.pts", "zero.replay"] {
        let link = dir.join(name);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let out =
            run_for(&["check", &shown(&link)], None, Duration::from_secs(1)).expect("no hang on /dev/zero");
        assert_eq!(
            stderr(&out).trim_end(),
            format!("{}:0: not a regular file: a device", shown(&link))
        );
        std::fs::remove_file(&link).unwrap();
    }
    let out = run_for(&["replay", &shown(&fifo)], None, Duration::from_secs(1)).expect("no hang");
    assert_eq!(
        stderr(&out).trim_end(),
        format!("{}:0: not a regular file: a named pipe", shown(&fifo))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn oversized_files_are_refused_by_their_cap() {
    let dir = scratch("big");
    let pts = dir.join("comments.pts");
    // 2 MiB of comments, twice the cap of point files and of TOML files.
    let line = format!("#{}\n", "x".repeat(1023));
    std::fs::write(&pts, line.repeat(2048)).unwrap();
    check_fails(
        &pts,
        &format!("{}:0: file too large: more than 1048576 bytes", shown(&pts)),
    );
    let table = dir.join("table.toml");
    std::fs::write(&table, line.repeat(2048)).unwrap();
    check_fails(
        &table,
        &format!("{}:0: file too large: more than 1048576 bytes", shown(&table)),
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_line_ending_and_a_byte_order_mark_read_alike() {
    for f in ["bom.pts", "crlf.pts", "cr.pts"] {
        let out = ossos(&["check", &shown(&hostile(&format!("text/{f}")))]);
        assert_eq!(out.status.code(), Some(0), "{f}: {}", stderr(&out));
        assert_eq!(String::from_utf8_lossy(&out.stdout), "ok: 1 files checked\n");
    }
    // And they are the same skeleton.
    let rest = shown(&hostile("text/bom.pts"));
    for f in ["crlf.pts", "cr.pts"] {
        let pose = ossos(&[
            "pose",
            "--rest",
            &rest,
            "--to",
            &shown(&hostile(&format!("text/{f}"))),
        ]);
        assert_eq!(
            String::from_utf8_lossy(&pose.stdout),
            "hip 0.000000 1.000000 0.000000\nknee 0.000000 0.500000 0.000000\n"
        );
    }
}

#[test]
fn hidden_characters_in_names_are_shown_escaped() {
    let nul = hostile("text/nul_name.pts");
    check_fails(
        &nul,
        &format!(
            "{}:2: bad joint name 'knee\\0': names are 1 to 64 characters of A-Z a-z 0-9 _ -",
            shown(&nul)
        ),
    );
    let esc = hostile("text/escape_name.pts");
    check_fails(
        &esc,
        &format!(
            "{}:2: bad joint name '\\u{{1b}}[31mknee': names are 1 to 64 characters of A-Z a-z 0-9 _ -",
            shown(&esc)
        ),
    );
}

#[test]
fn a_missing_file_is_reported_at_the_line_that_names_it() {
    let body = hostile("body_missing_model/body.toml");
    let out = ossos(&["check", &shown(&body)]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.starts_with(&format!("{}:3: model 'nope.obj': cannot read: ", shown(&body))),
        "{err}"
    );
    let machine = hostile("machines/lost.toml");
    let out = ossos(&["check", &shown(&machine)]);
    let err = stderr(&out);
    assert!(
        err.starts_with(&format!(
            "{}:3: table 'nope/table.toml': cannot read: ",
            shown(&machine)
        )),
        "{err}"
    );
}

#[test]
fn play_names_the_file_the_content_lacks() {
    let assets = scratch("assets");
    let copy = Command::new("cp")
        .arg("-r")
        .arg(root().join("assets/skeleton"))
        .arg(root().join("assets/bodies"))
        .arg(root().join("assets/machines"))
        .arg(&assets)
        .status()
        .unwrap();
    assert!(copy.success());
    std::fs::remove_file(assets.join("machines/patrol.toml")).unwrap();
    let out = run_for(
        &["play", "--headless", "--ticks", "1"],
        Some(&assets),
        Duration::from_secs(60),
    )
    .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out).trim_end(),
        format!(
            "{}:0: the arena needs the machine 'patrol', which is missing",
            shown(&assets.join("machines/patrol.toml"))
        )
    );
    // A pose the table names that is a folder: at the table's line.
    std::fs::remove_file(assets.join("skeleton/crouch.pts")).unwrap();
    std::fs::create_dir(assets.join("skeleton/crouch.pts")).unwrap();
    let out = run_for(
        &["play", "--headless", "--ticks", "1"],
        Some(&assets),
        Duration::from_secs(60),
    )
    .unwrap();
    let err = stderr(&out);
    assert!(
        err.starts_with(&format!("{}:", shown(&assets.join("skeleton/table.toml")))),
        "{err}"
    );
    assert!(err.contains("has no file"), "{err}");
    std::fs::remove_dir_all(&assets).unwrap();
}

#[test]
fn integers_out_of_range_get_the_fields_own_message() {
    let table = hostile("ticks/table.toml");
    check_fails(
        &table,
        &format!(
            "{}:6: ticks must be 1 to 36000, not 9223372036854775808",
            shown(&table)
        ),
    );
}

#[test]
fn an_obj_index_of_zero_says_where_indices_start() {
    let obj = hostile("models/zero_index.obj");
    check_fails(
        &obj,
        &format!(
            "{}:5: face vertex index 0: OBJ indices start at 1 (or count back from -1)",
            shown(&obj)
        ),
    );
}

#[test]
fn check_warns_about_what_loads_but_is_likely_not_meant() {
    let obj = hostile("models/colour.obj");
    let out = ossos(&["check", &shown(&obj)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mtl = shown(&hostile("models/colour.mtl"));
    assert_eq!(
        stderr(&out),
        format!(
            "{mtl}:2: warning: colour 'Kd 5 -1 0' has a component outside 0 to 1: it is clamped\n\
             {mtl}:3: warning: texture map 'nope.png' is missing (textures are not drawn; the colour is)\n"
        )
    );
    let machine = hostile("machines/warned.toml");
    let out = ossos(&["check", &shown(&machine)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let m = shown(&machine);
    assert_eq!(
        stderr(&out),
        format!(
            "{m}:6: warning: the exit of 'idle' to 'cheer' has weight 0 and never fires (only the player's machine takes exits in order)\n\
             {m}:13: warning: state 'wave' can never be left: no exit of it can fire but back to itself\n\
             {m}:18: warning: state 'cheer' is never entered: no exit leads to it from the start\n\
             {m}:23: warning: state 'rest' can never be left: no exit of it can fire but back to itself\n\
             {m}:23: warning: the exit of 'rest' to 'idle' has weight 0 and never fires (only the player's machine takes exits in order)\n\
             {m}:29: warning: state 'lonely' is never entered: no exit leads to it from the start\n"
        )
    );
    // The demo's own content draws no warning.
    let out = ossos(&["check", &shown(&root().join("assets"))]);
    assert_eq!((out.status.code(), stderr(&out)), (Some(0), String::new()));
}

#[test]
fn a_recording_killed_midway_replays_to_its_last_checkpoint() {
    let dir = scratch("killed");
    let file = dir.join("run.replay");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args([
            "play",
            "--headless",
            "--ticks",
            "100000000",
            "--autopilot",
            "--record",
        ])
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for two checkpoints on disk, then kill it.
    let start = Instant::now();
    while std::fs::read_to_string(&file).map_or(0, |t| t.matches("\ncheck ").count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(60), "no checkpoint written");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(!text.contains("\nend "), "the run was to last far longer");
    let out = ossos(&["replay", &shown(&file)]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.starts_with(&format!(
            "{}:0: the recording was cut short (it has no end): it holds ",
            shown(&file)
        )),
        "{err}"
    );
    let out = ossos(&["check", &shown(&file)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("cut short"), "{}", stderr(&out));
    let out = ossos(&["replay", "--partial", &shown(&file)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.starts_with("replay ok: "), "{said}");
    assert!(
        said.trim_end()
            .ends_with(" (cut short: verified up to its last checkpoint)"),
        "{said}"
    );
    // The verified ticks are a whole number of checkpoints.
    let ticks: u64 = said.split(' ').nth(2).unwrap().parse().unwrap();
    assert!(ticks >= 120 && ticks.is_multiple_of(60), "{said}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn recording_to_a_full_disk_is_an_error() {
    let out = ossos(&["play", "--headless", "--ticks", "10", "--record", "/dev/full"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).starts_with("/dev/full:0: cannot write: "),
        "{}",
        stderr(&out)
    );
}
