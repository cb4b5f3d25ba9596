//! The offscreen renderer: a device, a target texture and a padded readback buffer.

use std::sync::Arc;

use image::RgbaImage;

use super::painter::{FramePainter, TARGET_FORMAT};
use super::scene::SceneStatics;
use super::{Camera, CameraOptions, GpuContext, GpuInfo, Layers, RenderError, RenderOptions};
use crate::sim::snapshot::{Timeline, TimelineInfo};

struct Slot {
    target: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    /// Submission and map result of the frame in flight in this slot.
    pending: Option<(
        wgpu::SubmissionIndex,
        std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    )>,
}

/// A frame submitted with [`Renderer::submit`], to be read back with [`Renderer::read_back`].
#[derive(Debug)]
#[must_use]
pub struct PendingFrame {
    slot: usize,
}

/// Renders frames of a timeline into images. Create once, render many frames.
pub struct Renderer {
    gpu: GpuContext,
    painter: FramePainter,
    opts: RenderOptions,
    /// Two targets, so that frame N+1 can be recorded and submitted before frame N is read back.
    slots: [Slot; 2],
    next_slot: usize,
    padded_row: u32,
    /// Statics of the last timeline, keyed by its address and info.
    cache: Option<(usize, TimelineInfo, Arc<SceneStatics>)>,
}

impl Renderer {
    pub fn new(opts: &RenderOptions) -> Result<Self, RenderError> {
        opts.validate()?;
        let gpu = GpuContext::new(opts.backend)?;
        let max = gpu.max_texture_side();
        if opts.width > max || opts.height > max {
            return Err(RenderError::InvalidOptions(format!(
                "image size {}x{} exceeds this device's limit of {max} pixels a side",
                opts.width, opts.height
            )));
        }
        let painter = FramePainter::new(&gpu.device, TARGET_FORMAT, opts.aa);
        let padded_row = (opts.width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let slot = || {
            let target = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("pivot target"),
                size: wgpu::Extent3d {
                    width: opts.width,
                    height: opts.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: TARGET_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = target.create_view(&Default::default());
            let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pivot readback"),
                size: padded_row as u64 * opts.height as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            Slot {
                target,
                view,
                readback,
                pending: None,
            }
        };
        let slots = [slot(), slot()];
        gpu.take_errors()?;
        Ok(Self {
            gpu,
            painter,
            opts: opts.clone(),
            slots,
            next_slot: 0,
            padded_row,
            cache: None,
        })
    }

    pub fn options(&self) -> &RenderOptions {
        &self.opts
    }

    /// Changes the camera for the following frames.
    pub fn set_camera(&mut self, camera: CameraOptions) -> Result<(), RenderError> {
        let opts = RenderOptions {
            camera,
            ..self.opts.clone()
        };
        opts.validate()?;
        self.opts = opts;
        Ok(())
    }

    /// Changes what the following frames show.
    pub fn set_layers(&mut self, layers: Layers) {
        self.opts.layers = layers;
    }

    pub fn gpu_info(&self) -> &GpuInfo {
        &self.gpu.info
    }

    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// Statics of `timeline` (sampled over its whole duration once, then cached).
    pub fn statics(&mut self, timeline: &dyn Timeline) -> Arc<SceneStatics> {
        let key = timeline as *const dyn Timeline as *const () as usize;
        if let Some((k, info, st)) = &self.cache
            && *k == key
            && info == timeline.info()
        {
            return st.clone();
        }
        let st = Arc::new(SceneStatics::new(timeline));
        self.cache = Some((key, timeline.info().clone(), st.clone()));
        st
    }

    /// Forgets the cached statics. The cache is keyed by the timeline's address and its
    /// `TimelineInfo`; call this if a timeline's data change behind an unchanged info.
    pub fn clear_cache(&mut self) {
        self.cache = None;
    }

    /// The camera used for `timeline` (the same for every frame).
    pub fn camera(&mut self, timeline: &dyn Timeline) -> Camera {
        let st = self.statics(timeline);
        FramePainter::camera_moved(
            &st,
            &self.opts.camera,
            &self.opts.layers,
            self.opts.width,
            self.opts.height,
            self.opts.camera_move,
        )
    }

    /// Where the spacecraft bodies (not dry) of the frame at `t` land in the image, for
    /// [`super::testing::check_not_blank`].
    pub fn expected_bodies(
        &mut self,
        timeline: &dyn Timeline,
        t: f64,
    ) -> Vec<super::testing::ExpectedBody> {
        let st = self.statics(timeline);
        let cam = self.camera(timeline);
        let snap = timeline.snapshot(t);
        let min_px = 3.0
            * (self.opts.height as f32 / 720.0)
                .min(self.opts.width as f32 / 1280.0)
                .max(0.75);
        snap.spacecraft
            .iter()
            .enumerate()
            .take(st.n)
            .filter(|(_, s)| !s.dry && s.fuel > 0.0)
            .filter_map(|(i, s)| {
                let (x, y, depth) = cam.project(st.local(&s.position))?;
                let r_px = (st.sphere_radius / cam.world_per_pixel(depth)).max(min_px);
                Some(super::testing::ExpectedBody {
                    x,
                    y,
                    r_px,
                    rgb: st.colors[i],
                })
            })
            .collect()
    }

    /// Renders the maneuver at time `t` (clamped to the timeline) into an image.
    pub fn render(&mut self, timeline: &dyn Timeline, t: f64) -> Result<RgbaImage, RenderError> {
        let mut img = RgbaImage::new(self.opts.width, self.opts.height);
        self.render_into(timeline, t, &mut img)?;
        Ok(img)
    }

    /// Like [`Self::render`], reusing `img` (resized if needed).
    pub fn render_into(
        &mut self,
        timeline: &dyn Timeline,
        t: f64,
        img: &mut RgbaImage,
    ) -> Result<(), RenderError> {
        let p = self.submit(timeline, t)?;
        self.read_back(p, img)
    }

    /// Records and submits the frame at `t` without waiting for it. At most two frames may be
    /// in flight: read the older one back before submitting a third.
    pub fn submit(&mut self, timeline: &dyn Timeline, t: f64) -> Result<PendingFrame, RenderError> {
        let st = self.statics(timeline);
        let t = if t.is_finite() {
            t.clamp(0.0, st.duration)
        } else {
            0.0
        };
        let snap = timeline.snapshot(t);
        let (w, h) = (self.opts.width, self.opts.height);
        let k = self.next_slot;
        if self.slots[k].pending.is_some() {
            return Err(RenderError::Gpu(
                "two frames already in flight: read one back first".into(),
            ));
        }
        let dev = &self.gpu.device;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("pivot frame"),
        });
        let slot = &self.slots[k];
        let cam = FramePainter::camera_moved(
            &st,
            &self.opts.camera,
            &self.opts.layers,
            w,
            h,
            self.opts.camera_move,
        );
        self.painter.draw_with_camera(
            dev,
            &self.gpu.queue,
            &mut enc,
            &slot.view,
            w,
            h,
            &st,
            &snap,
            &cam,
            &self.opts.layers,
        )?;
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &slot.target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &slot.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        let index = self.gpu.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        slot.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        if let Err(e) = self.gpu.take_errors() {
            // Leave the slot free for the next frame.
            let _ = dev.poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            });
            if let Ok(Ok(())) = rx.try_recv() {
                slot.readback.unmap();
            }
            return Err(e);
        }
        self.slots[k].pending = Some((index, rx));
        self.next_slot = 1 - k;
        Ok(PendingFrame { slot: k })
    }

    /// Waits for a submitted frame and copies it into `img` (resized if needed).
    pub fn read_back(
        &mut self,
        frame: PendingFrame,
        img: &mut RgbaImage,
    ) -> Result<(), RenderError> {
        let (w, h) = (self.opts.width, self.opts.height);
        let slot = &mut self.slots[frame.slot];
        let Some((index, rx)) = slot.pending.take() else {
            return Err(RenderError::Gpu("this frame was already read back".into()));
        };
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let mapped = rx
            .recv()
            .map_err(|_| RenderError::Gpu("readback was dropped".into()))?;
        mapped.map_err(|e| RenderError::Gpu(format!("readback failed: {e}")))?;
        let copied = match slot.readback.get_mapped_range(..) {
            Ok(data) => {
                if img.width() != w || img.height() != h {
                    *img = RgbaImage::new(w, h);
                }
                let row = (w * 4) as usize;
                let out: &mut [u8] = img;
                for (y, dst) in out.chunks_exact_mut(row).enumerate() {
                    let s = y * self.padded_row as usize;
                    dst.copy_from_slice(&data[s..s + row]);
                }
                Ok(())
            }
            Err(e) => Err(RenderError::Gpu(format!("readback failed: {e}"))),
        };
        slot.readback.unmap();
        copied?;
        self.gpu.take_errors()
    }
}
