//! The demo window: a fixed-tick simulation with interpolated rendering.
//!
//! Also the player's devices mapped to actions (`keys`), recording and scripted
//! play.

mod keys;
#[cfg(target_arch = "wasm32")]
mod web;

use std::path::Path;

use engine::render::wgpu;
use sim::World;
use sim::autopilot::Autopilot;
use sim::input::{Action, Controls, TickInput};
use sim::replay::{InputRecord, RecordFile, Recorder};
use sim::world::TICK_HZ;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, ModifiersState, PhysicalKey};
use winit::window::WindowId;
// `std::time::Instant` on native; the page's clock (`performance.now()`) in the browser.
use web_time::{Duration, Instant};

use super::camera::Orbit;
use super::hud::{Hud, hud};
use super::loading::Loaded;
use super::menu::Menu;
use super::presenter::Presenter;
use super::snapshot::Snapshot;
use super::surface::{Drag, Gpu, wheel_steps};
use crate::devices::from_gilrs;
use crate::output::Messages;

/// Why a window draws nothing (bits of [`App::hidden`]).
#[derive(Debug, Clone, Copy)]
enum Hidden {
    /// Another window covers it entirely.
    Covered = 1,
    /// Minimised (iconified).
    Minimised = 2,
    /// Its surface has no pixels.
    ZeroSize = 4,
}

struct App {
    loaded: Loaded,
    world: World,
    controls: Controls,
    prev: Snapshot,
    cur: Snapshot,
    presenter: Presenter,
    gpu: Option<Gpu>,
    error: Option<Messages>,
    last: Instant,
    accumulator: f64,
    /// The pause menu, while it is open (the simulation is paused).
    menu: Option<Menu>,
    /// Direction keys held, in the order pressed.
    held: Vec<KeyCode>,
    modifiers: ModifiersState,
    /// The left stick's last menu step (-1, 0, 1): one step per push.
    stick_step: i8,
    /// Leave at the next turn of the loop (the menu's Quit).
    quit: bool,
    /// Why the window is hidden, if it is: covered, minimised, of zero
    /// size ([`Hidden`]'s bits). Hidden, nothing is drawn, no tick runs, and
    /// the loop wakes ten times a second (devices, window events).
    hidden: u8,
    /// When the window's minimised state was last asked.
    hidden_asked: Instant,
    /// When `run_window` was called; the first frame's time is logged.
    started: Option<Instant>,
    /// Debug overlay: 0 off, 1 skeletons and labels over the meshes, 2
    /// skeletons and labels instead of the meshes.
    overlay: u8,
    help: bool,
    gilrs: Option<gilrs::Gilrs>,
    /// The gamepads' rumble of the last blow, while it plays.
    rumble: Option<gilrs::ff::Effect>,
    notices: Vec<(String, Instant)>,
    frames: u32,
    fps: f32,
    fps_since: Instant,
    drag: Drag,
    /// The camera's pitch and distance (the yaw is the controls').
    orbit: Orbit,
    max_ticks: Option<u64>,
    smoke: bool,
    resized_once: bool,
    recorder: Option<RecordFile>,
    script: Option<(Vec<InputRecord>, usize, TickInput)>,
    autopilot: Option<Autopilot>,
    /// The names of swaps over the characters.
    callouts: super::callouts::Callouts,
    /// When the player last moved the camera (mouse or right stick); a
    /// while after, it swings back behind the player as he moves.
    camera_moved: Instant,
    /// The camera comes round behind the player (the re-centre key or
    /// button), until it is there.
    recentre: bool,
    /// In the browser, the surface and device being made (a promise
    /// there): the renderer is made by `about_to_wait` once they come.
    #[cfg(target_arch = "wasm32")]
    connecting: web::Connecting,
}

impl App {
    fn tick(&mut self) {
        // The camera swings back behind a moving player left alone a while
        // (or at once, asked to): its yaw is the tick's input, so it goes
        // into the replay like a hand on the mouse.
        let dt = 1.0 / TICK_HZ as f32;
        if self.controls.orbit_rate != 0.0 {
            self.camera_moved = Instant::now();
        }
        let heading = self.world.characters[0].heading() as f32;
        let moving = self.controls.moving();
        let idle = self.camera_moved.elapsed().as_secs_f32() > super::camera::SWING_AFTER;
        if self.recentre {
            let (yaw, there) = super::camera::come_round(self.controls.yaw, heading, dt);
            self.controls.yaw = yaw;
            self.recentre = !there;
        } else if moving && idle {
            self.controls.yaw = super::camera::swing_back(self.controls.yaw, heading, dt);
        }
        // Sampled once per tick: a slow frame runs several ticks, each with
        // its own input, never one tick's input twice.
        let live = self.controls.sample(dt);
        let input = if let Some((records, cursor, current)) = &mut self.script {
            let tick = self.world.tick + 1;
            while let Some(r) = records.get(*cursor).filter(|r| r.tick <= tick) {
                *current = TickInput {
                    move_x: r.move_x,
                    move_y: r.move_y,
                    yaw: r.yaw,
                    buttons: r.buttons,
                };
                *cursor += 1;
            }
            *current
        } else if let Some(pilot) = &mut self.autopilot {
            pilot.input(&self.world, &self.loaded.content)
        } else {
            live
        };
        std::mem::swap(&mut self.prev, &mut self.cur);
        self.world.step(&self.loaded.content, input);
        if let Some(r) = &mut self.recorder
            && let Err(e) = r.tick(&self.world, input)
        {
            // The file keeps what was flushed (it reads up to its last
            // checkpoint); the run goes on, and ends with status 1.
            log::error!("{e}; recording stopped");
            self.recorder = None;
            self.error.get_or_insert_with(Vec::new).push(e.to_string());
        }
        self.cur.capture(&self.world, &self.loaded.content);
        self.callouts.update(&self.world);
        self.cur.name_swaps(&self.callouts);
        if let (Some(strength), Some(gilrs)) = (self.cur.jolt, &mut self.gilrs) {
            // The effect plays while it is held; the next one replaces it.
            self.rumble = crate::devices::rumble(gilrs, strength);
        }
    }

    /// Takes the window's surface and renderer `g`.
    fn adopt(&mut self, mut g: Gpu) {
        g.renderer.cast_shadows_with(&self.loaded.shadow_casters());
        self.gpu = Some(g);
    }

    /// The gamepads' events since the last call, handled.
    fn poll_devices(&mut self) {
        let mut actions = Vec::new();
        if let Some(gilrs) = &mut self.gilrs {
            while let Some(ev) = gilrs.next_event() {
                actions.extend(from_gilrs(&ev.event));
            }
        }
        for a in actions {
            self.handle(a);
        }
    }

    /// Sets or clears one reason the window is hidden (see
    /// [`App::hidden`]).
    fn set_hidden(&mut self, why: Hidden, on: bool) {
        let was = self.hidden;
        let bit = why as u8;
        self.hidden = if on { was | bit } else { was & !bit };
        if (was == 0) == (self.hidden == 0) {
            return;
        }
        if on {
            log::info!("window hidden ({why:?}): drawing and ticks stop");
        } else {
            log::info!("window shown ({why:?} no more): drawing again");
            // No catching up on the time hidden.
            self.last = Instant::now();
            if let Some(g) = &self.gpu {
                g.window.request_redraw();
            }
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f64().min(0.25);
        self.last = now;
        self.orbit.update(dt as f32);
        if self.menu.is_none() {
            self.accumulator += dt;
            let step = 1.0 / f64::from(TICK_HZ);
            while self.accumulator >= step {
                self.tick();
                self.accumulator -= step;
            }
        }
        if let Some(max) = self.max_ticks {
            if self.smoke && !self.resized_once && self.world.tick >= max / 2 {
                self.resized_once = true;
                if let Some(g) = &self.gpu {
                    let _ = g
                        .window
                        .request_inner_size(winit::dpi::PhysicalSize::new(800, 500));
                }
            }
            if self.world.tick >= max {
                event_loop.exit();
                return;
            }
        }
        self.frames += 1;
        if self.fps_since.elapsed() >= Duration::from_millis(500) {
            self.fps = self.frames as f32 / self.fps_since.elapsed().as_secs_f32();
            // Soak runs read this: frame rate and the tick, twice a second.
            log::debug!("fps {:.1} at tick {}", self.fps, self.world.tick);
            self.frames = 0;
            self.fps_since = Instant::now();
        }
        let alpha = if self.menu.is_some() {
            1.0
        } else {
            (self.accumulator * f64::from(TICK_HZ)) as f32
        };
        self.notices.retain(|(_, t)| t.elapsed() < Duration::from_secs(4));
        let Some(g) = &mut self.gpu else { return };
        if g.config.width == 0 || g.config.height == 0 {
            // Minimised: nothing to draw into.
            return;
        }
        // The player first: the camera follows where it is posed, and the
        // others are posed only where the camera or the light may show them.
        let (bodies, alpha, labels) = (&self.loaded.bodies, alpha.clamp(0.0, 1.0), self.overlay > 0);
        self.presenter
            .update_player(bodies, &self.prev, &self.cur, alpha, labels);
        let camera = self.orbit.camera(
            self.presenter.player_feet(),
            self.controls.yaw,
            super::camera::ground,
        );
        let aspect = g.config.width as f32 / g.config.height as f32;
        let sight = Presenter::sight(&self.cur, camera, aspect);
        self.presenter
            .update_others(bodies, &self.prev, &self.cur, alpha, labels, Some(&sight));
        // High-DPI: text keeps its size in logical pixels.
        let scale = g.window.scale_factor() as f32;
        let mut texts = hud(Hud {
            fps: self.fps,
            tick: self.world.tick,
            smooth: self.world.smooth,
            feet: self.world.plant,
            menu: self.menu.map(|m| m.text()),
            bout: self.cur.bout(),
            prompt: self.cur.prompt(),
            screen: (g.config.width as f32 / scale, g.config.height as f32 / scale),
            notices: self.notices.iter().map(|(n, _)| n.as_str()),
            help: self.help,
        });
        super::hud::scaled(&mut texts, scale);
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(g.renderer.device(), &g.config);
                return;
            }
            _ => return,
        };
        let view = g.view(&frame);
        let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
        let mut desc = self.presenter.frame(
            &self.cur,
            camera,
            self.overlay > 0,
            &texts,
            &mut draws,
            &mut skeletons,
        );
        desc.meshes = self.overlay < 2;
        g.renderer.render(&desc, &view);
        g.window.pre_present_notify();
        g.renderer.queue().present(frame);
        g.presented += 1;
        if let Some(started) = self.started.take() {
            log::info!(
                "first frame presented {:.2} s after start",
                started.elapsed().as_secs_f32()
            );
        }
    }
}

impl ApplicationHandler for App {
    #[cfg(not(target_arch = "wasm32"))]
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match super::surface::open(event_loop, "Ossos", &self.loaded.models()) {
            Ok(g) => self.adopt(g),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if let Err(e) = self.connecting.start(event_loop) {
            log::error!("{}", e.join("\n"));
            event_loop.exit();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Occluded(covered) => self.set_hidden(Hidden::Covered, covered),
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::Resized(size) => {
                self.set_hidden(Hidden::ZeroSize, size.width == 0 || size.height == 0);
                if let Some(g) = &mut self.gpu
                    && g.resize(size)
                {
                    log::info!("surface resized to {}x{}", size.width, size.height);
                }
            }
            WindowEvent::KeyboardInput {
                event, is_synthetic, ..
            } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return;
                };
                // A synthetic press is a key already held when the window
                // took the focus (X11 sends them, sometimes for the very
                // key that gave the focus): it holds a direction, but
                // presses no button, as a repeat does not.
                self.key(
                    code,
                    event.state == ElementState::Pressed,
                    event.repeat || is_synthetic,
                );
                if self.quit {
                    event_loop.exit();
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left | MouseButton::Right,
                ..
            } => {
                self.drag.button(state);
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((yaw, pitch)) = self.drag.moved(position) {
                    self.handle(Action::OrbitBy(yaw));
                    self.orbit.tilt_by(pitch);
                    self.camera_moved = Instant::now();
                }
            }
            WindowEvent::MouseWheel { delta, .. } => self.orbit.zoom_by(wheel_steps(delta)),
            WindowEvent::RedrawRequested if self.hidden == 0 => {
                self.redraw(event_loop);
                if let Some(g) = &self.gpu {
                    g.window.request_redraw();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // In the browser: the surface and device, once they have come
        // (here, where the loop always passes, hidden or not).
        #[cfg(target_arch = "wasm32")]
        if self.gpu.is_none() {
            match self.connecting.take() {
                Some(Ok(c)) => {
                    let mut g = c.with_renderer(&self.loaded.models());
                    // The canvas may have changed size while they came.
                    let size = g.window.inner_size();
                    if (size.width, size.height) != (g.config.width, g.config.height) {
                        g.resize(size);
                    }
                    g.window.request_redraw();
                    self.adopt(g);
                }
                Some(Err(e)) => {
                    log::error!("ossos: {e}");
                    event_loop.exit();
                }
                None => {}
            }
        }
        self.poll_devices();
        if self.quit {
            event_loop.exit();
            return;
        }
        // Minimised is a state some platforms only answer when asked.
        if self.hidden_asked.elapsed() >= Duration::from_millis(500) {
            self.hidden_asked = Instant::now();
            if let Some(minimised) = self.gpu.as_ref().and_then(|g| g.window.is_minimized()) {
                self.set_hidden(Hidden::Minimised, minimised);
            }
        }
        event_loop.set_control_flow(if self.hidden != 0 {
            ControlFlow::WaitUntil(Instant::now() + Duration::from_millis(100))
        } else if cfg!(target_arch = "wasm32") {
            // The page's frames come from requestAnimationFrame (each
            // redraw asks the next); polling would spin a core.
            ControlFlow::Wait
        } else {
            ControlFlow::Poll
        });
    }
}

/// How a window run plays.
#[derive(Debug, Clone)]
pub struct WindowRun {
    /// The seed.
    pub seed: u64,
    /// Close after this many ticks.
    pub max_ticks: Option<u64>,
    /// Record the run here.
    pub record: Option<std::path::PathBuf>,
    /// A scripted player instead of the controls.
    pub autopilot: bool,
    /// Recorded inputs to play instead of the controls (a replay shown).
    pub script: Option<Vec<InputRecord>>,
    /// In the browser: WebGPU, WebGL2 or either.
    #[cfg(target_arch = "wasm32")]
    pub backend: engine::render::WebBackend,
}

impl Default for WindowRun {
    fn default() -> WindowRun {
        WindowRun {
            seed: 1,
            max_ticks: None,
            record: None,
            autopilot: false,
            script: None,
            #[cfg(target_arch = "wasm32")]
            backend: engine::render::WebBackend::Either,
        }
    }
}

/// Opens the demo window and runs until it is closed.
///
/// With `max_ticks`, until that many ticks have run (the smoke test). In
/// the browser the window is a canvas added to the page, and this returns
/// as soon as the loop is started (with the content's errors, if any).
pub fn run_window(assets: &Path, run: WindowRun) -> Result<(), Messages> {
    let started = Instant::now();
    let loaded = Loaded::load(assets)?;
    let world = loaded.world(run.seed)?;
    let recorder = match &run.record {
        Some(path) => {
            let hash = sim::replay::assets_hash(assets).map_err(|e| vec![e.to_string()])?;
            let recorder = Recorder::new(run.seed, hash, world.characters.len());
            Some(RecordFile::create(path, recorder).map_err(|e| vec![e.to_string()])?)
        }
        None => None,
    };
    let max_ticks = run.max_ticks;
    let event_loop = EventLoop::new().map_err(|e| vec![format!("ossos: cannot open a window: {e}")])?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut cur = Snapshot::default();
    cur.capture(&world, &loaded.content);
    let mut presenter = Presenter::new(&loaded.bodies, &cur);
    presenter.set_far(loaded.far_bodies());
    let app = App {
        controls: Controls::default(),
        prev: cur.clone(),
        cur,
        presenter,
        gpu: None,
        error: None,
        last: Instant::now(),
        accumulator: 0.0,
        menu: None,
        held: Vec::new(),
        modifiers: ModifiersState::empty(),
        stick_step: 0,
        quit: false,
        hidden: 0,
        hidden_asked: Instant::now(),
        started: Some(started),
        overlay: 0,
        help: false,
        gilrs: crate::devices::gamepads(),
        rumble: None,
        notices: Vec::new(),
        frames: 0,
        fps: 0.0,
        fps_since: Instant::now(),
        drag: Drag::default(),
        orbit: Orbit::default(),
        max_ticks,
        smoke: std::env::var_os("OSSOS_SMOKE").is_some(),
        resized_once: false,
        recorder,
        script: run.script.map(|s| (s, 0, TickInput::default())),
        autopilot: run.autopilot.then(Autopilot::default),
        callouts: super::callouts::Callouts::default(),
        camera_moved: Instant::now(),
        recentre: false,
        #[cfg(target_arch = "wasm32")]
        connecting: web::Connecting::new(run.backend),
        loaded,
        world,
    };
    run_loop(event_loop, app)
}

/// Runs `app` until its window closes; then logs the size it ended at,
/// finishes the recording and returns the errors met.
#[cfg(not(target_arch = "wasm32"))]
fn run_loop(event_loop: EventLoop<()>, mut app: App) -> Result<(), Messages> {
    event_loop
        .run_app(&mut app)
        .map_err(|e| vec![format!("ossos: the window failed: {e}")])?;
    // The smoke test reads this line: the size the window ended at and that
    // frames reached the screen at that size.
    if let Some(g) = &app.gpu {
        log::info!(
            "window closed: surface {}x{}, {} frames presented at that size",
            g.config.width,
            g.config.height,
            g.presented
        );
    }
    if let Some(r) = app.recorder.take() {
        r.finish().map_err(|e| vec![e.to_string()])?;
    }
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Starts `app`'s loop in the page: it runs on after this returns, from the
/// page's events; errors from then on are logged (the page shows them).
#[cfg(target_arch = "wasm32")]
fn run_loop(event_loop: EventLoop<()>, app: App) -> Result<(), Messages> {
    use winit::platform::web::EventLoopExtWebSys;
    event_loop.spawn_app(app);
    Ok(())
}
