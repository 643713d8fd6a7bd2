//! Devices and targets: adapters, an offscreen colour target and its read-back, PNG output.
//!
//! Finding an adapter comes with a clear error when there is none; the target
//! reads back to RGBA bytes.

use std::path::Path;
use std::sync::Arc;

/// Why rendering could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter: names what was tried.
    #[error("no graphics adapter found (tried backends {backends}): {reason}")]
    NoAdapter {
        /// The backends asked for.
        backends: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The adapter refused a device.
    #[error("the adapter refused a device: {0}")]
    Device(String),
    /// A surface could not be made for the window.
    #[error("cannot render to the window: {0}")]
    Surface(String),
    /// Reading the frame back failed.
    #[error("cannot read the frame back: {0}")]
    Readback(String),
    /// Writing a file failed.
    #[error("{path}:0: cannot write: {message}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

/// The colour format of every target (linear shading, sRGB storage).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An instance honouring `WGPU_BACKEND` (e.g. `vulkan`, `gl`), Vulkan and
/// GL otherwise.
#[cfg(not(target_arch = "wasm32"))]
#[must_use]
pub fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var_os("WGPU_BACKEND").is_none() {
        desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL;
    }
    wgpu::Instance::new(desc)
}

/// The browser's API: which of WebGPU and WebGL2 the page asks for.
#[cfg(target_arch = "wasm32")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WebBackend {
    /// WebGPU where the browser gives an adapter, WebGL2 otherwise.
    Either,
    /// WebGPU only.
    WebGpu,
    /// WebGL2 only.
    WebGl2,
}

/// An instance on the browser's WebGPU or WebGL2 (`backend`).
///
/// For [`WebBackend::Either`], WebGPU is kept only where the browser gives
/// one of its adapters (a browser may offer the API with none behind it).
#[cfg(target_arch = "wasm32")]
pub async fn web_instance(backend: WebBackend) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = match backend {
        WebBackend::Either => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
        WebBackend::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
        WebBackend::WebGl2 => wgpu::Backends::GL,
    };
    if backend == WebBackend::Either {
        wgpu::util::new_instance_with_webgpu_detection(desc).await
    } else {
        wgpu::Instance::new(desc)
    }
}

/// [`request_device`], waited for (not in the browser, where nothing may block).
#[cfg(not(target_arch = "wasm32"))]
pub fn device(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), RenderError> {
    pollster::block_on(request_device(instance, surface))
}

/// An adapter (for `surface` when given) and a device on it. The adapter
/// chosen is logged at info level (name, backend, device type, driver).
///
/// The device is asked for WebGL2's limits only (the renderer needs no
/// more), with the adapter's largest textures and buffers. An error on the
/// device that no call returns and no error scope catches (a validation
/// error, running out of memory) is logged with `log::error!` (and written
/// to standard error when no logger takes it) and ends the process with
/// status 1, instead of wgpu's default panic; in the browser, where a page
/// has no status, it is only logged. A device lost (other than by its
/// own destruction) is logged as an error.
pub async fn request_device(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), RenderError> {
    let backends = if cfg!(target_arch = "wasm32") {
        "the browser's WebGPU and WebGL2".to_owned()
    } else {
        std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan, gl".to_owned())
    };
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| RenderError::NoAdapter {
            backends,
            reason: e.to_string(),
        })?;
    let info = adapter.get_info();
    log::info!(
        "graphics adapter: {} ({:?}, {:?}), driver {} {}",
        info.name,
        info.backend,
        info.device_type,
        info.driver,
        info.driver_info
    );
    // WebGL2's limits (no storage buffers, no compute: the renderer uses
    // neither), with pictures, windows and buffers as large as the adapter
    // allows (WebGL2's 2,048 is smaller than a 1440p screen).
    let limits = wgpu::Limits {
        max_buffer_size: adapter.limits().max_buffer_size,
        ..wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits())
    };
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("ossos"),
            required_limits: limits,
            ..wgpu::DeviceDescriptor::default()
        })
        .await
        .map_err(|e| RenderError::Device(e.to_string()))?;
    device.on_uncaptured_error(Arc::new(on_device_error));
    device.set_device_lost_callback(|reason, message| {
        if reason != wgpu::DeviceLostReason::Destroyed {
            log::error!("the graphics device was lost: {message}");
        }
    });
    Ok((adapter, device, queue))
}

/// The device's handler of errors nothing else catches: logs the error and
/// exits with status 1 (in the browser, only logs it).
fn on_device_error(error: wgpu::Error) {
    log::error!("the graphics device failed: {error}");
    #[cfg(not(target_arch = "wasm32"))]
    {
        if !log::log_enabled!(log::Level::Error) {
            eprintln!("error: the graphics device failed: {error}");
        }
        std::process::exit(1);
    }
}

/// A `width` × `height` 2D texture of `format` for `usage`: one mip level, one sample.
///
/// For every target: colour, depth, the shadow map.
pub(super) fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// An offscreen colour target with a buffer to read it back.
pub struct Offscreen {
    /// The texture rendered into.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
}

impl Offscreen {
    /// A `width` × `height` target.
    #[must_use]
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Offscreen {
        let texture = texture_2d(
            device,
            "offscreen",
            (width, height),
            COLOR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let padded_row =
            (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Offscreen {
            texture,
            view,
            readback,
            width,
            height,
            padded_row,
        }
    }

    /// Width and height.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Copies the target to memory: RGBA8 (sRGB), rows top to bottom.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, RenderError> {
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([enc.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut out = Vec::with_capacity((self.width * self.height * 4) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in data.chunks(self.padded_row as usize).take(self.height as usize) {
                out.extend_from_slice(&row[..(self.width * 4) as usize]);
            }
        }
        self.readback.unmap();
        Ok(out)
    }
}

/// Writes RGBA8 pixels as a PNG.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), RenderError> {
    let err = |m: String| RenderError::Write {
        path: path.display().to_string(),
        message: m,
    };
    let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(|e| err(e.to_string()))?;
    w.write_image_data(rgba).map_err(|e| err(e.to_string()))?;
    w.finish().map_err(|e| err(e.to_string()))
}
