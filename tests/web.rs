//! The browser build as its users meet it: the site built by the README's
//! web line exactly as written, served over loopback and opened in headless
//! Chromium (`game/web/tools/browse.mjs`, the DevTools protocol over a pipe).
//!
//! The page's headless runs give the native binary's `state-hash` lines;
//! a recording made in the page verifies with `ossos replay`, and one made
//! by `ossos play --record` verifies in the page; a module that does not
//! load is named on the page. Needs `node` and `chromium` (the README's
//! test line installs them).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Arc, Mutex, Once};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn ossos(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ossos"))
        .args(args)
        .output()
        .expect("the ossos binary runs")
}

/// The command of the README's web line: the code block right after the
/// `<!-- web-line` comment.
fn web_line() -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let after = &readme[readme.find("<!-- web-line").expect("README.md has a web line")..];
    let block = &after[after.find("```sh\n").expect("a sh block after the web line") + 6..];
    block[..block.find('\n').unwrap()].to_owned()
}

/// Builds the site once per test process, by the README's web line.
fn site() -> PathBuf {
    static BUILT: Once = Once::new();
    BUILT.call_once(|| {
        let out = Command::new("bash")
            .arg("-c")
            .arg(web_line())
            .current_dir(root())
            .output()
            .expect("bash runs");
        assert!(
            out.status.success(),
            "the README's web line failed:\n{}",
            text(&out.stderr)
        );
    });
    let site = root().join("target/web");
    for f in ["index.html", "ossos_web.wasm"] {
        assert!(site.join(f).is_file(), "the web line made no target/web/{f}");
    }
    site
}

/// A static file server on loopback: the files of `dir`, and `extra` (name
/// to bytes) beside them. Returns its address.
fn serve(dir: PathBuf, extra: BTreeMap<String, Vec<u8>>) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let at = format!("http://{}", listener.local_addr().unwrap());
    let extra = Arc::new(Mutex::new(extra));
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let mut request = String::new();
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            if reader.read_line(&mut request).is_err() {
                continue;
            }
            // The rest of the header, up to its blank line.
            let mut line = String::new();
            while reader.read_line(&mut line).is_ok_and(|n| n > 2) {
                line.clear();
            }
            let path = request.split(' ').nth(1).unwrap_or("/");
            let name = path.split('?').next().unwrap_or("").trim_start_matches('/');
            let name = if name.is_empty() { "index.html" } else { name };
            let body = extra.lock().unwrap().get(name).cloned().or_else(|| {
                (!name.contains(".."))
                    .then(|| std::fs::read(dir.join(name)).ok())
                    .flatten()
            });
            let kind = match Path::new(name).extension().and_then(|e| e.to_str()) {
                Some("html") => "text/html; charset=utf-8",
                Some("wasm") => "application/wasm",
                _ => "application/octet-stream",
            };
            let head = match &body {
                Some(b) => format!(
                    "HTTP/1.0 200 OK\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n\r\n",
                    b.len()
                ),
                None => "HTTP/1.0 404 Not Found\r\nContent-Length: 0\r\n\r\n".to_owned(),
            };
            let _ = stream.write_all(head.as_bytes());
            let _ = stream.write_all(body.as_deref().unwrap_or_default());
        }
    });
    at
}

/// What the page at `url` shows: `ID: TEXT` lines of `waits`, and `eval:`
/// of `eval`.
fn browse(url: &str, waits: &[&str], eval: Option<&str>) -> String {
    let mut cmd = Command::new("node");
    cmd.arg(root().join("game/web/tools/browse.mjs")).arg(url);
    for w in waits {
        cmd.args(["--wait", w]);
    }
    if let Some(e) = eval {
        cmd.args(["--eval", e]);
    }
    let out = cmd.output().expect("node runs (install nodejs)");
    assert!(out.status.success(), "browse.mjs {url}: {}", text(&out.stderr));
    text(&out.stdout)
}

fn shown<'a>(page: &'a str, id: &str) -> &'a str {
    page.lines()
        .find_map(|l| l.strip_prefix(&format!("{id}: ")))
        .unwrap_or_default()
}

#[test]
fn the_pages_headless_runs_give_the_native_hashes() {
    let at = serve(site(), BTreeMap::new());
    for seed in 1..=5 {
        let native = ossos(&[
            "play",
            "--headless",
            "--ticks",
            "600",
            "--seed",
            &seed.to_string(),
            "--autopilot",
        ]);
        let want = text(&native.stdout).lines().last().unwrap_or_default().to_owned();
        let page = browse(
            &format!("{at}/index.html?headless&ticks=600&seed={seed}&autopilot"),
            &["state-hash", "message"],
            None,
        );
        assert_eq!(shown(&page, "state-hash"), want, "seed {seed}: {page}");
        assert_eq!(shown(&page, "message"), "", "seed {seed}");
    }
}

#[test]
fn recordings_verify_from_the_page_to_native_and_back() {
    let dir = std::env::temp_dir().join(format!("ossos-web-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Native to the page.
    let native = dir.join("native.replay");
    let rec = ossos(
        &[
            "play",
            "--headless",
            "--ticks",
            "300",
            "--seed",
            "4",
            "--autopilot",
            "--record",
        ]
        .iter()
        .copied()
        .chain([native.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert!(rec.status.success(), "{}", text(&rec.stderr));
    let want = text(&rec.stdout).lines().last().unwrap_or_default()[11..].to_owned();
    let mut extra = BTreeMap::new();
    extra.insert("native.replay".to_owned(), std::fs::read(&native).unwrap());
    let mut bad = std::fs::read(&native).unwrap();
    let at_tick = text(&bad).find("\nend ").unwrap();
    bad.truncate(at_tick + 1);
    extra.insert("cut.replay".to_owned(), bad);
    let at = serve(site(), extra);
    let page = browse(
        &format!("{at}/index.html?replay=native.replay"),
        &["verified", "message"],
        None,
    );
    assert_eq!(
        shown(&page, "verified"),
        format!("replay ok: 300 ticks, hash {want}"),
        "{page}"
    );
    let page = browse(
        &format!("{at}/index.html?replay=cut.replay"),
        &["verified", "message"],
        None,
    );
    assert_eq!(
        shown(&page, "message"),
        "cut.replay:0: the recording was cut short (it has no end): it holds 300 ticks up to its last checkpoint"
    );
    // The page to native.
    let page = browse(
        &format!("{at}/index.html?headless&ticks=240&seed=6&autopilot"),
        &["state-hash"],
        Some("window.ossosRecording"),
    );
    // The recording, less the newline `console.log` put after it.
    let recording = page.split_once("eval: ").map(|(_, r)| r).unwrap_or_default();
    let recording = recording.strip_suffix('\n').unwrap_or(recording);
    let from_page = dir.join("page.replay");
    std::fs::write(&from_page, recording).unwrap();
    let verified = ossos(&["replay", from_page.to_str().unwrap()]);
    assert!(verified.status.success(), "{}", text(&verified.stderr));
    let hash = &shown(&page, "state-hash")[11..];
    assert_eq!(
        text(&verified.stdout).trim_end(),
        format!("replay ok: 240 ticks, hash {hash}")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_module_that_does_not_load_is_named_on_the_page() {
    let mut extra = BTreeMap::new();
    extra.insert("ossos_web.wasm".to_owned(), b"\0asm but not a module".to_vec());
    let at = serve(site(), extra);
    let page = browse(
        &format!("{at}/index.html?headless&ticks=1&seed=1"),
        &["state-hash", "message"],
        None,
    );
    assert_eq!(shown(&page, "state-hash"), "");
    assert!(
        shown(&page, "message").starts_with("ossos_web.wasm:0: cannot load the game's module: "),
        "{page}"
    );
}
