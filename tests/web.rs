//! The browser build as its users meet it: the site built by the README's
//! web line exactly as written, served over loopback and opened in headless
//! Chromium (`game/web/tools/browse.mjs`, the DevTools protocol over a pipe).
//!
//! The page's headless runs give the native binary's `state-hash` lines;
//! a recording made in the page verifies with `ossos replay`, and one made
//! by `ossos play --record` verifies in the page; a module or script that
//! does not load is named on the page; the game plays in the page on WebGL2
//! and (where Chromium's flags give an adapter) WebGPU, its picture not
//! blank, and takes a gamepad (the Gamepad API's, through gilrs). Needs `node` and `chromium` (the README's test line installs them).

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
    for f in ["index.html", "ossos_web.js", "ossos_web_bg.wasm"] {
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
                Some("js") => "text/javascript",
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
    browse_with(url, waits, eval, (&[], ""))
}

/// [`browse`] with more of `browse.mjs`'s arguments, and Chromium's `flags`.
fn browse_with(url: &str, waits: &[&str], eval: Option<&str>, (more, flags): (&[&str], &str)) -> String {
    let mut cmd = Command::new("node");
    cmd.env("CHROMIUM_FLAGS", flags);
    cmd.arg(root().join("game/web/tools/browse.mjs")).arg(url);
    for w in waits {
        cmd.args(["--wait", w]);
    }
    if let Some(e) = eval {
        cmd.args(["--eval", e]);
    }
    cmd.args(more);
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
fn a_module_or_script_that_does_not_load_is_named_on_the_page() {
    let mut extra = BTreeMap::new();
    extra.insert("ossos_web_bg.wasm".to_owned(), b"\0asm but not a module".to_vec());
    let at = serve(site(), extra);
    for query in ["headless&ticks=1&seed=1", "seed=1"] {
        let page = browse(
            &format!("{at}/index.html?{query}"),
            &["state-hash", "message"],
            None,
        );
        assert_eq!(shown(&page, "state-hash"), "");
        assert!(
            shown(&page, "message").starts_with("ossos_web_bg.wasm:0: cannot load the game's module: "),
            "{query}: {page}"
        );
    }
    let mut extra = BTreeMap::new();
    extra.insert("ossos_web.js".to_owned(), b"export default oops(;".to_vec());
    let at = serve(site(), extra);
    let page = browse(&format!("{at}/index.html"), &["message"], None);
    assert!(
        shown(&page, "message").starts_with("ossos_web.js:0: cannot load the game's script: "),
        "{page}"
    );
}

/// Chromium's flags for WebGPU on SwiftShader's Vulkan (headless).
const WEBGPU_FLAGS: &str = "--enable-unsafe-webgpu --enable-features=Vulkan --use-vulkan=swiftshader \
    --use-webgpu-adapter=swiftshader --use-angle=swiftshader --enable-unsafe-swiftshader --disable-gpu-sandbox";

/// True once the playing page has presented its first frame or shown an error.
const PLAYING: &str =
    "window.ossosFirstFrameMs !== undefined || document.getElementById('message').textContent";

/// The page playing seed 2 on `backend` (Chromium given `flags`) for two
/// seconds after its first frame: what it shows (`eval:` the frames drawn),
/// and its screenshot's RGBA pixels.
fn playing(at: &str, backend: &str, flags: &str) -> (String, Vec<u8>) {
    let shot = std::env::temp_dir().join(format!("ossos-web-{backend}-{}.png", std::process::id()));
    let page = browse_with(
        &format!("{at}/index.html?seed=2&backend={backend}"),
        &["status", "message"],
        Some("window.ossosFrames"),
        (
            &[
                "--until",
                PLAYING,
                "--linger",
                "2000",
                "--screenshot",
                shot.to_str().unwrap(),
            ],
            flags,
        ),
    );
    let pixels = std::fs::read(&shot).map(|png| decode(&png)).unwrap_or_default();
    let _ = std::fs::remove_file(&shot);
    (page, pixels)
}

fn decode(png_bytes: &[u8]) -> Vec<u8> {
    let mut reader = png::Decoder::new(std::io::Cursor::new(png_bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf.chunks(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
        other => panic!("a screenshot in {other:?}"),
    }
}

/// Not blank: the most common colour covers under half the picture, and
/// there are hundreds of colours (the sky, the tiles, the shaded bodies).
fn assert_drawn(pixels: &[u8], what: &str) {
    assert!(!pixels.is_empty(), "{what}: no screenshot");
    let mut counts = BTreeMap::new();
    for p in pixels.chunks(4) {
        *counts.entry([p[0], p[1], p[2]]).or_insert(0usize) += 1;
    }
    let most = counts.values().max().copied().unwrap_or(0);
    let total = pixels.len() / 4;
    assert!(
        most * 2 < total,
        "{what}: one colour covers {most} of {total} pixels"
    );
    assert!(counts.len() > 300, "{what}: only {} colours", counts.len());
}

#[test]
fn the_game_plays_in_the_page_on_webgl2_and_webgpu() {
    let at = serve(site(), BTreeMap::new());
    let (page, pixels) = playing(&at, "webgl2", "");
    assert_eq!(shown(&page, "message"), "", "{page}");
    assert!(
        shown(&page, "eval").parse::<u32>().is_ok_and(|f| f > 0),
        "frames drawn: {page}"
    );
    assert_drawn(&pixels, "WebGL2");
    let (page, pixels) = playing(&at, "webgpu", WEBGPU_FLAGS);
    if shown(&page, "message").contains("no graphics adapter") {
        eprintln!("no WebGPU adapter in this Chromium with {WEBGPU_FLAGS}: WebGL2 only");
        return;
    }
    assert_eq!(shown(&page, "message"), "", "{page}");
    assert_drawn(&pixels, "WebGPU");
}

/// A gamepad of the standard mapping, as `navigator.getGamepads()` gives it
/// (the page's own is empty headless): no button held, until the test
/// presses one (`window.pad.buttons[i]`).
const FAKE_GAMEPAD: &str = "window.pad = { id: 'Ossos test pad', index: 0, connected: true, \
    mapping: 'standard', timestamp: 0, axes: [0, 0, 0, 0], \
    buttons: Array.from({ length: 17 }, () => ({ pressed: false, touched: false, value: 0 })) }; \
    navigator.getGamepads = () => [window.pad];";

#[test]
fn a_gamepad_plays_in_the_page() {
    let at = serve(site(), BTreeMap::new());
    // Connected, then Start (standard button 9) opens the pause menu.
    let press_start = "(async () => { \
        const log = () => document.getElementById('log').textContent.split('\\n'); \
        const until = async (line) => { for (let i = 0; i < 100 && !log().includes(line); i++) \
            await new Promise((r) => setTimeout(r, 50)); return log().includes(line) ? line : log().join(' / '); }; \
        const connected = await until('gamepad connected'); \
        Object.assign(window.pad.buttons[9], { pressed: true, value: 1 }); \
        return connected + ' | ' + (await until('pause menu opened')); })()";
    let page = browse_with(
        &format!("{at}/index.html?backend=webgl2"),
        &["message"],
        Some(press_start),
        (&["--before", FAKE_GAMEPAD, "--until", PLAYING], ""),
    );
    assert_eq!(shown(&page, "message"), "", "{page}");
    assert_eq!(
        shown(&page, "eval"),
        "gamepad connected | pause menu opened",
        "{page}"
    );
}
