//! The module's entry points for the page (no wasm-bindgen: numbers in,
//! bytes out).
//!
//! The page writes a replay into the buffer [`ossos_input`] returns, calls
//! [`ossos_headless`] or [`ossos_verify`], then reads [`ossos_output`]'s
//! text (and [`ossos_recording`]'s) through the pointer and length getters.
//! A pointer stays valid until the next call. Status: 0 done, 1 an error
//! (the output holds its `PATH:LINE: message`).

use std::path::Path;
use std::sync::Mutex;

use crate::run::{Headless, headless, verify};

/// The buffers the page reads and writes.
struct Buffers {
    input: Vec<u8>,
    output: String,
    recording: String,
}

static BUFFERS: Mutex<Buffers> = Mutex::new(Buffers {
    input: Vec::new(),
    output: String::new(),
    recording: String::new(),
});

fn buffers() -> std::sync::MutexGuard<'static, Buffers> {
    BUFFERS.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Mounts the bundled assets, the first time only.
pub(crate) fn mount() {
    static MOUNT: std::sync::Once = std::sync::Once::new();
    MOUNT.call_once(|| {
        engine::file::mount(crate::bundled());
    });
}

/// A buffer of `len` bytes for the page to write a replay into.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_input(len: usize) -> *mut u8 {
    let mut b = buffers();
    b.input = vec![0; len];
    b.input.as_mut_ptr()
}

/// A headless run: `ticks` ticks of seed `seed`, the autopilot playing if
/// `autopilot` is not 0. The output is `state-hash HEX`, the recording the
/// run's replay file.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_headless(ticks: u64, seed: u64, autopilot: u32) -> u32 {
    mount();
    let run = Headless {
        ticks,
        seed,
        autopilot: autopilot != 0,
    };
    let done = headless(Path::new(crate::ASSETS), run);
    let mut b = buffers();
    match done {
        Ok(ran) => {
            b.output = ran.hash_line;
            b.recording = ran.recording;
            0
        }
        Err(e) => {
            b.output = e;
            b.recording.clear();
            1
        }
    }
}

/// Verifies the replay in the input buffer (named `name_len` bytes of its
/// start: the file's name, then its bytes). The output is `replay ok: ...`
/// or the error.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_verify(name_len: usize) -> u32 {
    mount();
    let input = std::mem::take(&mut buffers().input);
    let (name, bytes) = input.split_at(name_len.min(input.len()));
    let done = verify(Path::new(crate::ASSETS), &String::from_utf8_lossy(name), bytes);
    let mut b = buffers();
    let (text, status) = match done {
        Ok(t) => (t, 0),
        Err(e) => (e, 1),
    };
    b.output = text;
    status
}

/// The output text's address.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_output() -> *const u8 {
    buffers().output.as_ptr()
}

/// The output text's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_output_len() -> usize {
    buffers().output.len()
}

/// The last run's recording's address.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_recording() -> *const u8 {
    buffers().recording.as_ptr()
}

/// The last run's recording's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn ossos_recording_len() -> usize {
    buffers().recording.len()
}
