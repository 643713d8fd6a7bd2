//! A window's surface and renderer, and the mouse's drags and wheel.
//!
//! What the demo window and the viewer share.

use std::sync::Arc;

use engine::model::Model;
use engine::render::wgpu;
use engine::render::{RenderError, Renderer};
use winit::event::{ElementState, MouseScrollDelta};
use winit::window::Window;
#[cfg(not(target_arch = "wasm32"))]
use {super::loading::render_error, crate::output::Messages, winit::event_loop::ActiveEventLoop};

/// A window's surface and the renderer drawing into it.
pub(crate) struct Gpu {
    pub(crate) window: Arc<Window>,
    pub(crate) surface: wgpu::Surface<'static>,
    pub(crate) config: wgpu::SurfaceConfiguration,
    pub(crate) renderer: Renderer,
    /// The format frames are drawn in: the surface's, sRGB.
    pub(crate) view_format: wgpu::TextureFormat,
    /// Frames presented since the surface last took a new size.
    pub(crate) presented: u64,
    /// Held for as long as the device: a browser's WebGPU device is lost
    /// when its instance is collected.
    _instance: wgpu::Instance,
}

impl Gpu {
    /// Takes the window's new `size`: the surface and the renderer follow
    /// unless it has no pixels (minimised). Returns whether they did.
    pub(crate) fn resize(&mut self, size: winit::dpi::PhysicalSize<u32>) -> bool {
        self.config.width = size.width;
        self.config.height = size.height;
        self.presented = 0;
        if size.width == 0 || size.height == 0 {
            return false;
        }
        self.surface.configure(self.renderer.device(), &self.config);
        self.renderer.resize(size.width, size.height);
        true
    }

    /// A view of `frame` in [`Gpu::view_format`].
    pub(crate) fn view(&self, frame: &wgpu::SurfaceTexture) -> wgpu::TextureView {
        frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.view_format),
            ..wgpu::TextureViewDescriptor::default()
        })
    }
}

/// A mouse drag, held by either button, that orbits a camera.
#[derive(Debug, Default)]
pub(crate) struct Drag {
    /// The pointer's last place while a button is held (NaN until it
    /// first moves).
    last: Option<(f64, f64)>,
}

impl Drag {
    /// A button pressed starts a drag, released ends it.
    pub(crate) fn button(&mut self, state: ElementState) {
        self.last = (state == ElementState::Pressed).then_some((f64::NAN, f64::NAN));
    }

    /// The pointer moved to `position`: while dragging, the yaw and pitch (radians) it asks for.
    ///
    /// None for the first move.
    pub(crate) fn moved(&mut self, position: winit::dpi::PhysicalPosition<f64>) -> Option<(f32, f32)> {
        let (x, y) = self.last?;
        self.last = Some((position.x, position.y));
        x.is_finite().then(|| {
            (
                ((position.x - x) * -0.008) as f32,
                ((position.y - y) * 0.006) as f32,
            )
        })
    }
}

/// A wheel's turn in clicks (40 pixels of a touchpad's scroll make one).
pub(crate) fn wheel_steps(delta: MouseScrollDelta) -> f32 {
    // A notch is one step, however many lines the system scrolls for it.
    match delta {
        MouseScrollDelta::LineDelta(_, lines) => lines.clamp(-1.0, 1.0),
        MouseScrollDelta::PixelDelta(p) => ((p.y / 40.0) as f32).clamp(-1.0, 1.0),
    }
}

/// Opens a window titled `title`, 1280x720 logical pixels, with a renderer of `models`.
///
/// The surface is [`connect`]'s, waited for, and a redraw is asked. Errors
/// come as the command line prints them.
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn open(event_loop: &ActiveEventLoop, title: &str, models: &[&Model]) -> Result<Gpu, Messages> {
    let attrs = Window::default_attributes()
        .with_title(title)
        .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0));
    let window = event_loop
        .create_window(attrs)
        .map_err(|e| vec![format!("ossos: cannot open a window: {e}")])?;
    let g = pollster::block_on(connect(engine::render::instance(), Arc::new(window)))
        .map_err(render_error)?
        .with_renderer(models);
    g.window.request_redraw();
    Ok(g)
}

/// A window's surface with a device for it, before the renderer is made.
pub(crate) struct Connected {
    instance: wgpu::Instance,
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    device: wgpu::Device,
    queue: wgpu::Queue,
    view_format: wgpu::TextureFormat,
}

/// The surface of `window` on `inst` and a device for it, configured (vsync
/// unless `OSSOS_PRESENT=immediate`).
///
/// Frames are drawn in sRGB: the surface's own format where it offers the
/// sRGB one, else (a WebGPU canvas, whose formats are linear) a view of it
/// in sRGB.
pub(crate) async fn connect(instance: wgpu::Instance, window: Arc<Window>) -> Result<Connected, RenderError> {
    let surface = instance
        .create_surface(window.clone())
        .map_err(|e| RenderError::Surface(e.to_string()))?;
    let (adapter, device, queue) = engine::render::request_device(&instance, Some(&surface)).await?;
    let size = window.inner_size();
    let mut config = surface
        .get_default_config(&adapter, size.width.max(1), size.height.max(1))
        .ok_or_else(|| RenderError::Surface("the adapter cannot present to this window".to_owned()))?;
    // Vsync unless asked otherwise (lavapipe would default to uncapped).
    config.present_mode = match std::env::var("OSSOS_PRESENT").as_deref() {
        Ok("immediate") => wgpu::PresentMode::AutoNoVsync,
        _ => wgpu::PresentMode::AutoVsync,
    };
    let view_format = config.format.add_srgb_suffix();
    if adapter.get_info().backend != wgpu::Backend::BrowserWebGpu {
        config.format = view_format;
    }
    config.view_formats = vec![view_format];
    surface.configure(&device, &config);
    Ok(Connected {
        instance,
        window,
        surface,
        config,
        device,
        queue,
        view_format,
    })
}

impl Connected {
    /// The window's [`Gpu`]: a renderer of `models` for this surface.
    pub(crate) fn with_renderer(self, models: &[&Model]) -> Gpu {
        let Connected {
            instance,
            window,
            surface,
            config,
            device,
            queue,
            view_format,
        } = self;
        let renderer = Renderer::new(device, queue, view_format, (config.width, config.height), models);
        Gpu {
            window,
            surface,
            config,
            renderer,
            view_format,
            presented: 0,
            _instance: instance,
        }
    }
}
