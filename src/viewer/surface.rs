//! The window's wgpu surface: made for the event loop's display, configured for the frame's
//! format (not sRGB, so that the window's pixels equal the headless renderer's), acquired and
//! presented each frame, reconfigured when the window is resized.

use std::sync::Arc;
use std::time::Instant;

use egui::Rect;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::error::ViewerError;
use crate::render::{Backend, GpuContext, RenderError, copyable_target};

/// The window, its surface and the renderer's GPU context opened for it.
pub(crate) struct WindowSurface {
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    pub gpu: GpuContext,
    pub config: wgpu::SurfaceConfiguration,
    /// The format the frame is drawn in.
    pub view_format: wgpu::TextureFormat,
    /// The surface texture can be copied from (screenshots).
    pub copy_src: bool,
}

impl WindowSurface {
    /// The surface of `window` on `backend`, presenting with `present_mode`.
    pub fn new(
        event_loop: &ActiveEventLoop,
        window: Arc<Window>,
        backend: Backend,
        present_mode: wgpu::PresentMode,
    ) -> Result<Self, ViewerError> {
        let (surface, gpu) = window_gpu(event_loop, &window, backend)?;
        let sz = window.inner_size();
        let target = SurfaceTarget::new(&surface, &gpu.adapter, (sz.width, sz.height))?;
        let mut config = target.config;
        config.present_mode = present_mode;
        surface.configure(&gpu.device, &config);
        Ok(Self {
            window,
            surface,
            gpu,
            config,
            view_format: target.view_format,
            copy_src: target.copy_src,
        })
    }

    /// The surface's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// The window was resized to `w` x `h` (an empty window keeps the last size).
    pub fn resize(&mut self, w: u32, h: u32) {
        if w > 0 && h > 0 {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    /// The surface's next texture; none (and another redraw asked for) when there is none now.
    pub fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => Some(f),
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => Some(f),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                self.window.request_redraw();
                None
            }
            _ => {
                self.window.request_redraw();
                None
            }
        }
    }

    /// Submits the frame's commands and presents it; with `wait_for_gpu` (profiling) the GPU's
    /// work is waited for before presenting. Returns when it was submitted, drawn and presented.
    pub fn submit_and_present(
        &self,
        frame: wgpu::SurfaceTexture,
        cmds: wgpu::CommandBuffer,
        wait_for_gpu: bool,
    ) -> (wgpu::SubmissionIndex, [Instant; 3]) {
        let index = self.gpu.queue.submit([cmds]);
        let submitted = Instant::now();
        if wait_for_gpu {
            let _ = self.gpu.device.poll(wgpu::PollType::Wait {
                submission_index: Some(index.clone()),
                timeout: None,
            });
        }
        let drawn = Instant::now();
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        (index, [submitted, drawn, Instant::now()])
    }

    /// A texture like the surface's, that can be copied from.
    pub fn offscreen_texture(&self) -> wgpu::Texture {
        copyable_target(
            &self.gpu.device,
            "pivot view screenshot",
            self.size(),
            self.view_format,
        )
    }

    /// The rectangle `r` (points) in window pixels, `[x, y, w, h]`, inside the window and at
    /// least one pixel.
    pub fn pixels_of(&self, r: Rect, ppp: f32) -> [u32; 4] {
        pixels_of(r, ppp, self.size())
    }
}

/// [`WindowSurface::pixels_of`] for a window of `(sw, sh)` pixels.
fn pixels_of(r: Rect, ppp: f32, (sw, sh): (u32, u32)) -> [u32; 4] {
    let px = |v: f32| (v * ppp).round().max(0.0) as u32;
    let x0 = px(r.min.x).min(sw.saturating_sub(1));
    let y0 = px(r.min.y).min(sh.saturating_sub(1));
    let x1 = px(r.max.x).min(sw);
    let y1 = px(r.max.y).min(sh);
    [
        x0,
        y0,
        x1.saturating_sub(x0).max(1),
        y1.saturating_sub(y0).max(1),
    ]
}

/// The window's surface and the renderer's GPU context for it: the instance is made for the
/// event loop's display, the surface from that instance, then an adapter that can present to it.
fn window_gpu(
    event_loop: &ActiveEventLoop,
    window: &Arc<Window>,
    backend: Backend,
) -> Result<(wgpu::Surface<'static>, GpuContext), ViewerError> {
    let desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
        event_loop.owned_display_handle(),
    ));
    let instance = GpuContext::instance(desc, backend);
    let surface = instance
        .create_surface(window.clone())
        .map_err(ViewerError::Surface)?;
    let gpu =
        GpuContext::from_instance(instance, backend, Some(&surface)).map_err(|e| match e {
            RenderError::NoAdapter { .. } => ViewerError::NoAdapter,
            RenderError::Device { adapter, message } => ViewerError::Device { adapter, message },
            e => ViewerError::Render(e),
        })?;
    Ok((surface, gpu))
}

/// How the window's surface is configured.
struct SurfaceTarget {
    config: wgpu::SurfaceConfiguration,
    view_format: wgpu::TextureFormat,
    copy_src: bool,
}

impl SurfaceTarget {
    fn new(
        surface: &wgpu::Surface<'_>,
        adapter: &wgpu::Adapter,
        (w, h): (u32, u32),
    ) -> Result<Self, ViewerError> {
        let mut config = surface
            .get_default_config(adapter, w.max(1), h.max(1))
            .ok_or(ViewerError::SurfaceUnsupported)?;
        let caps = surface.get_capabilities(adapter);
        let plain = caps.formats.iter().copied().find(|f| {
            matches!(
                f,
                wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm
            )
        });
        let view_format = match plain {
            Some(f) => {
                config.format = f;
                f
            }
            None => {
                let f = config.format.remove_srgb_suffix();
                config.view_formats = vec![f];
                f
            }
        };
        let copy_src = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if copy_src {
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        config.alpha_mode = caps.alpha_modes[0];
        Ok(Self {
            config,
            view_format,
            copy_src,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::pos2;

    #[test]
    fn a_rectangle_in_pixels_stays_inside_the_window() {
        let r = Rect::from_min_max(pos2(0.0, 0.0), pos2(490.0, 369.2));
        assert_eq!(pixels_of(r, 2.0, (1280, 800)), [0, 0, 980, 738]);
        let out = Rect::from_min_max(pos2(-5.0, 900.0), pos2(2000.0, 950.0));
        assert_eq!(pixels_of(out, 1.0, (1280, 800)), [0, 799, 1280, 1]);
    }
}
