//! Frame time of the demo scene, headless at 1280x720, with 12, 100 and
//! 1,000 characters (more with `OSSOS_BENCH_COUNTS=12,100,1000,10000`), and
//! the CPU cost per frame split into animation (simulation tick + posing
//! the palettes of the characters the camera or the light may show, as
//! the window does), upload + command recording (`render`), the GPU's
//! work (waiting for the frame to finish), the shadow map's side the view
//! chose, and the CPU time of the whole process (every thread: the
//! software rasteriser's too) a frame, where the system says (Linux): on a
//! shared machine a steadier measure of a build's work than the wall
//! clock's frame time. `cargo bench -p game --bench frame`. Prints one
//! table; a benchmark binary, not a test.

use std::time::Instant;

use engine::render::Camera;
use engine::render::{Offscreen, Renderer, ScreenText, device, instance};
use game::app::{Loaded, Presenter, Snapshot};
use glam::Vec3;
use sim::World;
use sim::input::TickInput;

fn main() {
    if std::env::args().any(|a| a == "--list") {
        println!("frame: benchmark");
        return;
    }
    let counts: Vec<usize> = std::env::var("OSSOS_BENCH_COUNTS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![12, 100, 1000]);
    let frames: u32 = std::env::var("OSSOS_BENCH_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let loaded = Loaded::load(&assets).expect("assets load");
    let content = &loaded.content;
    let inst = instance();
    let (adapter, dev, queue) = device(&inst, None).expect("an adapter");
    let info = adapter.get_info();
    let size = (1280, 720);
    let target = Offscreen::new(&dev, size.0, size.1);
    let mut renderer = Renderer::new(dev, queue, engine::render::COLOR_FORMAT, size, &loaded.models());
    renderer.cast_shadows_with(&loaded.shadow_casters());
    println!(
        "adapter: {} ({:?}), {}x{}, {frames} frames each",
        info.name, info.backend, size.0, size.1
    );
    println!(
        "characters | posed | frame ms | fps   | animation ms | upload+record ms | GPU ms | draw calls | upload KiB | shadow map | CPU ms"
    );
    for n in counts {
        let mut world = World::crowd(content, 7, n).expect("crowd");
        let (mut prev, mut cur) = (Snapshot::default(), Snapshot::default());
        cur.capture(&world, content);
        let mut presenter = Presenter::new(&loaded.bodies, &cur);
        presenter.set_far(loaded.far_bodies());
        let (mut anim, mut record, mut gpu, mut total) = (0.0, 0.0, 0.0, 0.0);
        let mut cpu_from = None;
        let mut stats = Default::default();
        for f in 0..frames + 5 {
            if f == 5 {
                cpu_from = cpu_seconds();
            }
            let t0 = Instant::now();
            std::mem::swap(&mut prev, &mut cur);
            world.step(content, TickInput::default());
            cur.capture(&world, content);
            // As the window does: the player, then the others the camera or
            // the light may show.
            presenter.update_player(&loaded.bodies, &prev, &cur, 0.5, false);
            let camera = behind(cur_position(&world), 12.0 + (n as f32).sqrt());
            let sight = Presenter::sight(&cur, camera, size.0 as f32 / size.1 as f32);
            presenter.update_others(&loaded.bodies, &prev, &cur, 0.5, false, Some(&sight));
            let t1 = Instant::now();
            let texts: [ScreenText; 0] = [];
            let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
            let frame = presenter.frame(&cur, camera, false, &texts, &mut draws, &mut skeletons);
            stats = renderer.render(&frame, &target.view);
            let t2 = Instant::now();
            renderer
                .device()
                .poll(engine::render::wgpu::PollType::wait_indefinitely())
                .expect("GPU idle");
            let t3 = Instant::now();
            if f >= 5 {
                anim += (t1 - t0).as_secs_f64();
                record += (t2 - t1).as_secs_f64();
                gpu += (t3 - t2).as_secs_f64();
                total += (t3 - t0).as_secs_f64();
            }
        }
        let per = |x: f64| x * 1000.0 / f64::from(frames);
        let cpu = cpu_from
            .zip(cpu_seconds())
            .map_or_else(|| "-".to_owned(), |(from, to)| format!("{:.1}", per(to - from)));
        println!(
            "{n:>10} | {:>5} | {:>8.2} | {:>5.1} | {:>12.3} | {:>16.3} | {:>6.2} | {:>10} | {:>10.1} | {:>10} | {cpu:>6}",
            presenter.posed(),
            per(total),
            f64::from(frames) / total,
            per(anim),
            per(record),
            per(gpu),
            stats.draw_calls,
            stats.upload_bytes as f64 / 1024.0,
            format!("{0}x{0}", stats.shadow_side)
        );
    }
}

/// The CPU time this process has used, every thread, user and system,
/// from `/proc/self/stat` (in its clock ticks, a hundredth of a second on
/// Linux); `None` where there is no such file or it does not parse.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // After the command's name (in parentheses, maybe with spaces): the
    // state, then fields 4 on; user time is field 14, system time 15.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k - 3)?.parse::<u64>().ok();
    Some((ticks(14)? + ticks(15)?) as f64 / 100.0)
}

fn cur_position(world: &World) -> glam::Vec3 {
    world.characters[0].position.as_vec3()
}

/// The bench's camera, the same for every run and build: `distance` behind
/// the player along -Z and 0.55 of it up, looking 2 m ahead of its chest.
fn behind(player: Vec3, distance: f32) -> Camera {
    Camera {
        eye: player - Vec3::Z * distance + Vec3::Y * (distance * 0.55),
        target: player + Vec3::Y + Vec3::Z * 2.0,
        fov_y: 55f32.to_radians(),
    }
}
