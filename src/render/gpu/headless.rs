//! The offscreen renderer: a device, two target textures and their readbacks.

use std::sync::Arc;

use image::RgbaImage;

use super::context::{GpuContext, GpuInfo, Readback, copyable_target};
use super::formats::TARGET_FORMAT;
use super::options::RenderOptions;
use super::painter::FramePainter;
use crate::limits::SWARM_POINT_CLOUD;
use crate::render::cpu::camera::Camera;
use crate::render::cpu::frame::{Frame, FrameSnapshot};
use crate::render::cpu::options::{CameraOptions, Layers};
use crate::render::cpu::scene::SceneStatics;
use crate::render::cpu::view::ViewTarget;
use crate::render::error::RenderError;
use crate::sim::snapshot::{Timeline, TimelineInfo};

struct Slot {
    target: wgpu::Texture,
    view: wgpu::TextureView,
    readback: Readback,
}

/// A frame submitted with [`Renderer::submit`], to be read back with [`Renderer::read_back`].
#[derive(Debug)]
#[must_use]
pub struct PendingFrame {
    slot: usize,
}

/// Whether `b` is the info `a` was cloned from: equal, but for a swarm's names (10^6 of them,
/// compared each frame) a spread of 1 000 of them.
fn same_info(a: &TimelineInfo, b: &TimelineInfo) -> bool {
    let n = a.spacecraft_names.len();
    if n <= SWARM_POINT_CLOUD || b.spacecraft_names.len() != n {
        return a == b;
    }
    let step = n / 1000;
    let names = (0..n)
        .step_by(step)
        .chain([n - 1])
        .all(|i| a.spacecraft_names[i] == b.spacecraft_names[i]);
    names
        && a.scene_name == b.scene_name
        && a.initial_fuel == b.initial_fuel
        && a.max_thrust == b.max_thrust
        && a.mu.to_bits() == b.mu.to_bits()
        && a.model == b.model
        && a.rotation_boundaries == b.rotation_boundaries
}

/// Renders frames of a timeline into images. Create once, render many frames.
pub struct Renderer {
    gpu: GpuContext,
    painter: FramePainter,
    opts: RenderOptions,
    /// Two targets, so that frame N+1 can be recorded and submitted before frame N is read back.
    slots: [Slot; 2],
    next_slot: usize,
    /// Statics of the last timeline, keyed by its address and info.
    cache: Option<(usize, TimelineInfo, Arc<SceneStatics>)>,
}

fn slot(gpu: &GpuContext, width: u32, height: u32) -> Slot {
    let target = copyable_target(&gpu.device, "pivot target", (width, height), TARGET_FORMAT);
    Slot {
        view: target.create_view(&Default::default()),
        readback: Readback::new(&gpu.device, width, height, TARGET_FORMAT),
        target,
    }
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
        let slots = [
            slot(&gpu, opts.width, opts.height),
            slot(&gpu, opts.width, opts.height),
        ];
        gpu.take_errors()?;
        Ok(Self {
            gpu,
            painter,
            opts: opts.clone(),
            slots,
            next_slot: 0,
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
            && same_info(info, timeline.info())
        {
            return st.clone();
        }
        let st = Arc::new(SceneStatics::new(timeline));
        self.cache = Some((key, timeline.info().clone(), st.clone()));
        st
    }

    /// Forgets the cached statics. The cache is keyed by the timeline's address and its
    /// `TimelineInfo` (of a swarm's names, a spread of 1 000); call this if a timeline's data
    /// change behind an unchanged info.
    pub fn clear_cache(&mut self) {
        self.cache = None;
    }

    /// The view of `timeline`'s frames (the same for every frame).
    pub fn view(&mut self, timeline: &dyn Timeline) -> ViewTarget {
        let st = self.statics(timeline);
        self.view_of(&st)
    }

    /// The view of the frames of `st`.
    fn view_of(&self, st: &SceneStatics) -> ViewTarget {
        let o = &self.opts;
        ViewTarget::framed(st, &o.camera, &o.layers, (o.width, o.height), o.camera_move)
    }

    /// The camera used for `timeline` (the same for every frame).
    pub fn camera(&mut self, timeline: &dyn Timeline) -> Camera {
        self.view(timeline).camera
    }

    /// The time of a frame: `t` clamped to the timeline.
    fn clamp_time(st: &SceneStatics, t: f64) -> f64 {
        if t.is_finite() {
            t.clamp(0.0, st.duration)
        } else {
            0.0
        }
    }

    /// The plain data of the frame at `t` (clamped to the timeline): what [`Self::render`] draws.
    pub fn frame(&mut self, timeline: &dyn Timeline, t: f64) -> Frame {
        let st = self.statics(timeline);
        let snap = FrameSnapshot::at(&st, timeline, Self::clamp_time(&st, t));
        snap.frame(&st, &self.view_of(&st), &self.opts.layers)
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
        let snap = FrameSnapshot::at(&st, timeline, Self::clamp_time(&st, t));
        let k = self.next_slot;
        if self.slots[k].readback.is_pending() {
            return Err(RenderError::Gpu(
                "two frames already in flight: read one back first".into(),
            ));
        }
        let frame = snap.frame(&st, &self.view_of(&st), &self.opts.layers);
        let snap = snap.snapshot();
        let (dev, queue) = (&self.gpu.device, &self.gpu.queue);
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("pivot frame"),
        });
        let slot = &mut self.slots[k];
        self.painter
            .draw_frame((dev, queue), &mut enc, &slot.view, (&st, snap), &frame)?;
        slot.readback.copy_from(&mut enc, &slot.target);
        slot.readback.start_map(queue.submit([enc.finish()]));
        if let Err(e) = self.gpu.take_errors() {
            // Leave the slot free for the next frame.
            slot.readback.discard(dev);
            return Err(e);
        }
        self.next_slot = 1 - k;
        Ok(PendingFrame { slot: k })
    }

    /// Waits for a submitted frame and copies it into `img` (resized if needed).
    pub fn read_back(
        &mut self,
        frame: PendingFrame,
        img: &mut RgbaImage,
    ) -> Result<(), RenderError> {
        self.slots[frame.slot]
            .readback
            .read_into(&self.gpu.device, img)?;
        self.gpu.take_errors()
    }
}
