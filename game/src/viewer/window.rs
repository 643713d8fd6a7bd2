//! `ossos view DIR`: the viewer in a window, with a timeline, pause and step.

use std::time::Instant;

use engine::render::{DrawCharacter, wgpu};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, ModifiersState, PhysicalKey};
use winit::window::WindowId;

use super::Playhead;
use super::scene::{ViewScene, frame_desc};
use crate::app::surface::{Drag, Gpu, open, wheel_steps};
use crate::output::Messages;

struct Viewer {
    scene: ViewScene,
    head: Playhead,
    gpu: Option<Gpu>,
    error: Option<Messages>,
    last: Instant,
    drag: Drag,
    modifiers: ModifiersState,
    help: bool,
    presented: u64,
}

impl Viewer {
    fn key(&mut self, code: KeyCode, event_loop: &ActiveEventLoop) {
        let lib = self.scene.library();
        let shift = self.modifiers.shift_key();
        match code {
            KeyCode::Escape => event_loop.exit(),
            KeyCode::KeyQ if self.modifiers.control_key() || self.modifiers.super_key() => event_loop.exit(),
            KeyCode::Space => {
                self.head.playing = !self.head.playing;
                self.last = Instant::now();
                if self.head.playing {
                    log::info!("view playing from frame {:.1}", self.head.frame);
                } else {
                    log::info!("view paused at frame {:.1}", self.head.frame);
                }
            }
            KeyCode::ArrowRight | KeyCode::ArrowLeft => {
                let by = if shift { 10 } else { 1 } * if code == KeyCode::ArrowRight { 1 } else { -1 };
                self.head.step(lib, by);
                log::info!("view stepped to frame {:.1}", self.head.frame);
            }
            KeyCode::PageDown | KeyCode::PageUp => {
                self.head.to_key(lib, code == KeyCode::PageDown);
                log::info!("view went to the key at frame {:.1}", self.head.frame);
            }
            KeyCode::Home => self.head.step(lib, i64::MIN / 2),
            KeyCode::End => self.head.step(lib, i64::MAX / 2),
            KeyCode::Minus => self.head.speed_by(0.5),
            KeyCode::Equal => self.head.speed_by(2.0),
            KeyCode::KeyG => self.scene.beside = !self.scene.beside,
            KeyCode::KeyH | KeyCode::F1 => self.help = !self.help,
            _ => {}
        }
    }

    fn redraw(&mut self) {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.head.advance(self.scene.library(), dt);
        self.scene.pose(&self.head);
        let Some(g) = &mut self.gpu else { return };
        if g.config.width == 0 || g.config.height == 0 {
            return;
        }
        let scale = g.window.scale_factor() as f32;
        let screen = (g.config.width as f32 / scale, g.config.height as f32 / scale);
        let texts = self.scene.texts(&self.head, screen, scale, self.help);
        let labels = self.scene.labels();
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(g.renderer.device(), &g.config);
                return;
            }
            _ => return,
        };
        let view = g.view(&frame);
        let (lines, shown) = self.scene.lines();
        let draws: Vec<DrawCharacter<'_>> = self.scene.draws().into_iter().collect();
        g.renderer.render(
            &frame_desc(&self.scene, &texts, &labels, &lines[..shown], &draws),
            &view,
        );
        g.window.pre_present_notify();
        g.renderer.queue().present(frame);
        self.presented += 1;
        if self.presented == 1 {
            log::info!("view: first frame presented");
        }
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match open(event_loop, "Ossos view", &self.scene.models()) {
            Ok(g) => {
                self.gpu = Some(g);
                self.last = Instant::now();
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::Resized(size) => {
                // Of no size (minimised) it stops asking for frames; a
                // size again asks anew.
                if let Some(g) = &mut self.gpu
                    && g.resize(size)
                {
                    g.window.request_redraw();
                }
            }
            WindowEvent::KeyboardInput {
                event, is_synthetic, ..
            } => {
                // Held keys step on as they repeat; a synthetic press (a
                // key held as the window took the focus) does nothing.
                if event.state == ElementState::Pressed
                    && !is_synthetic
                    && let PhysicalKey::Code(code) = event.physical_key
                {
                    self.key(code, event_loop);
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
                    self.scene.orbit_by(yaw, pitch);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => self.scene.zoom_by(wheel_steps(delta)),
            WindowEvent::RedrawRequested => {
                self.redraw();
                if let Some(g) = &self.gpu
                    && g.config.width > 0
                    && g.config.height > 0
                {
                    g.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

/// `ossos view`: opens the viewer's window on `scene` until it is closed.
pub fn run_view(scene: ViewScene) -> Result<(), Messages> {
    let event_loop = EventLoop::new().map_err(|e| vec![format!("ossos: cannot open a window: {e}")])?;
    event_loop.set_control_flow(ControlFlow::Wait);
    log::info!(
        "view: {}, {} keys",
        scene.library().dir().display(),
        scene.library().keys().len()
    );
    let mut app = Viewer {
        head: Playhead::new(scene.library()),
        scene,
        gpu: None,
        error: None,
        last: Instant::now(),
        drag: Drag::default(),
        modifiers: ModifiersState::empty(),
        help: true,
        presented: 0,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| vec![format!("ossos: the window failed: {e}")])?;
    log::info!(
        "view closed: {} frames presented, at frame {:.1}",
        app.presented,
        app.head.frame
    );
    app.error.map_or(Ok(()), Err)
}
