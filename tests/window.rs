//! The windowed smoke test (its own target, `harness = false`: winit wants
//! the main thread, and this runs the game as a separate process under a
//! virtual X server). It opens the window, presents frames for 240 ticks,
//! resizes it half-way (`OSSOS_SMOKE`), and must close cleanly with status 0.
//! Needs `xvfb-run` (package xvfb) and a Vulkan or GL driver.

use std::process::Command;
use std::time::{Duration, Instant};

fn main() {
    let started = Instant::now();
    let mut child = Command::new("xvfb-run")
        .args([
            "-a",
            "-s",
            "-screen 0 1280x720x24",
            env!("CARGO_BIN_EXE_ossos"),
            "play",
            "--ticks",
            "240",
        ])
        .env("OSSOS_SMOKE", "1")
        .spawn()
        .expect("xvfb-run (apt-get install xvfb) runs the window");
    let status = loop {
        if let Some(s) = child.try_wait().expect("waiting for the window") {
            break s;
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the window did not close within 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "the window exited with {status}");
    println!(
        "window smoke test: opened, presented 240 ticks, resized, closed in {:.1} s",
        started.elapsed().as_secs_f32()
    );
    println!("1 passed, 0 failed");
}
