//! The demo's window in the browser: a canvas added to the page, its
//! surface and device made asynchronously (adapters and devices are
//! promises there, and nothing may block the page).

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use engine::render::{RenderError, WebBackend};
use winit::event_loop::ActiveEventLoop;
use winit::platform::web::WindowAttributesExtWebSys;
use winit::window::Window;

use crate::app::surface::{Connected, connect};
use crate::output::Messages;

/// The surface and device on their way, once the window is made.
pub(super) struct Connecting {
    backend: WebBackend,
    started: bool,
    done: Rc<RefCell<Option<Result<Connected, RenderError>>>>,
}

impl Connecting {
    /// Nothing started yet; the device will be on `backend`.
    pub(super) fn new(backend: WebBackend) -> Connecting {
        Connecting {
            backend,
            started: false,
            done: Rc::default(),
        }
    }

    /// Adds the game's canvas to the page (the first time only) and starts
    /// making its surface and device; a redraw is asked when they come.
    pub(super) fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Messages> {
        if std::mem::replace(&mut self.started, true) {
            return Ok(());
        }
        // The page's style sizes the canvas (the whole window); winit
        // follows its size in device pixels.
        let attrs = Window::default_attributes()
            .with_title("Ossos")
            .with_append(true)
            .with_focusable(true);
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| vec![format!("ossos: cannot make the game's canvas: {e}")])?,
        );
        let (done, backend) = (self.done.clone(), self.backend);
        wasm_bindgen_futures::spawn_local(async move {
            let instance = engine::render::web_instance(backend).await;
            let connected = connect(instance, window.clone()).await;
            *done.borrow_mut() = Some(connected);
            window.request_redraw();
        });
        Ok(())
    }

    /// The surface and device, or why there are none, once they have come (once).
    pub(super) fn take(&mut self) -> Option<Result<Connected, RenderError>> {
        self.done.borrow_mut().take()
    }
}
