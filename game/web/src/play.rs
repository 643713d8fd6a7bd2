//! The game drawn in the page: the demo's window (`game::app`) on a canvas,
//! WebGPU or WebGL2, keyboard, mouse and gamepads as on native.
//!
//! The page calls [`play`]; the game's log goes to the browser's console,
//! its last line to the page's `#status` (its last [`LOG_LINES`] lines to
//! the hidden `#log`), and its errors (and a panic's message) to
//! `#message`, so a failure is never a blank canvas.

use std::path::Path;

use engine::render::WebBackend;
use game::app::{WindowRun, run_window};
use wasm_bindgen::prelude::wasm_bindgen;

/// Starts the game with `seed` on `backend` (`webgpu`, `webgl2`, or
/// anything else for WebGPU where the browser gives an adapter, WebGL2
/// otherwise); the loop runs on from the page's events. Returns "" once
/// started, else the errors (`PATH:LINE: message`, one a line), which are
/// on the page already.
#[wasm_bindgen]
pub fn play(seed: u64, backend: &str) -> String {
    start_logging();
    crate::exports::mount();
    let run = WindowRun {
        seed,
        backend: match backend {
            "webgpu" => WebBackend::WebGpu,
            "webgl2" => WebBackend::WebGl2,
            _ => WebBackend::Either,
        },
        ..WindowRun::default()
    };
    match run_window(Path::new(crate::ASSETS), run) {
        Ok(()) => String::new(),
        Err(messages) => {
            let text = messages.join("\n");
            show(&text);
            text
        }
    }
}

/// The console logger and the panic hook, once.
fn start_logging() {
    static START: std::sync::Once = std::sync::Once::new();
    START.call_once(|| {
        if log::set_logger(&PAGE_LOG).is_ok() {
            log::set_max_level(log::LevelFilter::Info);
        }
        std::panic::set_hook(Box::new(|info| {
            let text = format!("ossos: the game stopped: {info}");
            web_sys::console::error_1(&text.as_str().into());
            show(&text);
        }));
    });
}

/// The page's element `id`, if it has one.
fn element(id: &str) -> Option<web_sys::Element> {
    web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(id))
}

/// Appends `text` to the page's `#message` (the errors' place).
fn show(text: &str) {
    let Some(el) = element("message") else {
        return;
    };
    let before = el.text_content().unwrap_or_default();
    let joined = if before.is_empty() {
        text.to_owned()
    } else {
        format!("{before}\n{text}")
    };
    el.set_text_content(Some(&joined));
}

/// The info lines the page's `#log` keeps.
const LOG_LINES: usize = 50;

/// The log, in the console; info lines and errors on the page as well.
struct PageLog;

static PAGE_LOG: PageLog = PageLog;

impl log::Log for PageLog {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        metadata.level() <= log::Level::Info
    }

    fn log(&self, record: &log::Record<'_>) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let text = format!("{}: {}", record.target(), record.args());
        let js = text.as_str().into();
        match record.level() {
            log::Level::Error => {
                web_sys::console::error_1(&js);
                show(&record.args().to_string());
            }
            log::Level::Warn => web_sys::console::warn_1(&js),
            _ => {
                web_sys::console::log_1(&js);
                let line = record.args().to_string();
                if let Some(el) = element("log") {
                    let kept = el.text_content().unwrap_or_default();
                    let from = kept.lines().count().saturating_sub(LOG_LINES - 1);
                    let mut lines: Vec<&str> = kept.lines().skip(from).collect();
                    lines.push(&line);
                    el.set_text_content(Some(&lines.join("\n")));
                }
                if let Some(el) = element("status") {
                    el.set_text_content(Some(&line));
                }
            }
        }
    }

    fn flush(&self) {}
}
