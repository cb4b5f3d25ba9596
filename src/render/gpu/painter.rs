//! The GPU layer's frame painter: uploads a [`Frame`] (its 3-D instances, and the overlay's
//! egui meshes and textures that the CPU layer made) and records it into any texture view: the
//! offscreen target of [`Renderer`](crate::render::Renderer) or a window's surface.

use glam::Vec3;

use super::context::uniform_binding;
use super::egui_paint::EguiPainter;
use super::formats::DEPTH_FORMAT;
use super::options::AntiAliasing;
use super::splat::CloudPainter;
use crate::render::cpu::frame::Frame;
use crate::render::cpu::overlay::{egui_context, overlay_meshes};
use crate::render::cpu::palette::BACKGROUND;
use crate::render::cpu::scene::SceneStatics;
use crate::render::cpu::style::{
    FrameFlags, Globals, LineInstance, SphereInstance, wgsl_constants,
};
use crate::render::cpu::view::Projection;
use crate::render::error::RenderError;
use crate::sim::snapshot::Snapshot;

static COMMON_WGSL: &str = include_str!("../../../shaders/common.wgsl");
static SPHERE_WGSL: &str = include_str!("../../../shaders/sphere.wgsl");
static LINE_WGSL: &str = include_str!("../../../shaders/line.wgsl");

struct InstanceBuffer {
    buf: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        let capacity = 4096;
        Self {
            buf: Self::alloc(device, label, capacity),
            capacity,
            label,
        }
    }

    fn alloc(device: &wgpu::Device, label: &'static str, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let len = bytes.len() as u64;
        if len == 0 {
            return;
        }
        if len > self.capacity {
            self.capacity = len.next_power_of_two();
            self.buf = Self::alloc(device, self.label, self.capacity);
        }
        queue.write_buffer(&self.buf, 0, bytes);
    }
}

struct Targets {
    width: u32,
    height: u32,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

/// The frame recorder. Create it once per device and target format.
pub struct FramePainter {
    format: wgpu::TextureFormat,
    aa: AntiAliasing,
    sample_count: u32,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    pipelines: Pipelines,
    sphere_buf: InstanceBuffer,
    ghost_buf: InstanceBuffer,
    line_buf: InstanceBuffer,
    grid_buf: InstanceBuffer,
    cloud: CloudPainter,
    targets: Option<Targets>,
    egui_ctx: egui::Context,
    egui_painter: EguiPainter,
    /// Textures the last overlay no longer needs, freed once it is drawn.
    pending_free: Vec<egui::TextureId>,
}

/// Vertex attributes at consecutive locations, packed in order.
fn vertex_attrs<const N: usize>(formats: [wgpu::VertexFormat; N]) -> [wgpu::VertexAttribute; N] {
    let mut offset = 0;
    let mut out = [wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x4,
        offset: 0,
        shader_location: 0,
    }; N];
    for (i, f) in formats.iter().enumerate() {
        out[i] = wgpu::VertexAttribute {
            format: *f,
            offset,
            shader_location: i as u32,
        };
        offset += f.size();
    }
    out
}

/// Source alpha over the target (straight alpha).
const BLEND: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::SrcAlpha,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
};

/// The pipelines of the 3-D scene.
struct Pipelines {
    spheres: wgpu::RenderPipeline,
    /// A swarm's spheres (its detailed bodies, markers): over its cloud of points, whatever
    /// their depth, as the cloud is a backdrop of one-pixel bodies.
    spheres_over: wgpu::RenderPipeline,
    ghosts: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
}

/// One instanced pipeline: its shader, instance layout and depth test.
struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    instances: wgpu::VertexBufferLayout<'a>,
    depth_write: bool,
    compare: wgpu::CompareFunction,
}

/// What every pipeline of a painter shares.
struct PipelineBase<'a> {
    device: &'a wgpu::Device,
    layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    sample_count: u32,
}

impl PipelineBase<'_> {
    fn module(&self, label: &str, src: &str) -> wgpu::ShaderModule {
        let text = format!("{}\n{COMMON_WGSL}\n{src}", wgsl_constants());
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(text.into()),
            })
    }

    fn pipeline(&self, spec: PipelineSpec) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.label),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: spec.module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(spec.instances)],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(spec.depth_write),
                    depth_compare: Some(spec.compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: self.sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: spec.module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        blend: Some(BLEND),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    fn pipelines(&self) -> Pipelines {
        use wgpu::VertexFormat::{Float32, Float32x4, Uint32};
        let sphere_mod = self.module("sphere", SPHERE_WGSL);
        let line_mod = self.module("line", LINE_WGSL);
        let sphere_attrs = vertex_attrs([Float32x4, Float32x4, Uint32, Float32]);
        let line_attrs =
            vertex_attrs([Float32x4, Float32x4, Float32x4, Float32x4, Uint32, Float32]);
        let sphere_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SphereInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &sphere_attrs,
        };
        let line_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &line_attrs,
        };
        let spec = |label, module, instances, depth_write, compare| PipelineSpec {
            label,
            module,
            instances,
            depth_write,
            compare,
        };
        use wgpu::CompareFunction::{Always, Less, LessEqual};
        Pipelines {
            spheres: self.pipeline(spec(
                "spheres",
                &sphere_mod,
                sphere_layout.clone(),
                true,
                Less,
            )),
            spheres_over: self.pipeline(spec(
                "spheres over a cloud",
                &sphere_mod,
                sphere_layout.clone(),
                true,
                Always,
            )),
            ghosts: self.pipeline(spec("ghosts", &sphere_mod, sphere_layout, false, LessEqual)),
            lines: self.pipeline(spec("lines", &line_mod, line_layout, false, LessEqual)),
        }
    }
}

impl FramePainter {
    /// `format` is the format of the views that the frames will be recorded into.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, aa: AntiAliasing) -> Self {
        let sample_count = aa.sample_count();
        let (globals, bgl, bind_group) = uniform_binding(
            device,
            "pivot globals",
            std::mem::size_of::<Globals>() as u64,
            wgpu::ShaderStages::VERTEX_FRAGMENT,
        );
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("pivot"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let base = PipelineBase {
            device,
            layout,
            format,
            sample_count,
        };
        let cloud = CloudPainter::new(device, format, sample_count);
        let egui_ctx = egui_context();
        Self {
            format,
            aa,
            sample_count,
            globals,
            bind_group,
            pipelines: base.pipelines(),
            sphere_buf: InstanceBuffer::new(device, "spheres"),
            ghost_buf: InstanceBuffer::new(device, "ghosts"),
            line_buf: InstanceBuffer::new(device, "lines"),
            grid_buf: InstanceBuffer::new(device, "grid"),
            cloud,
            targets: None,
            egui_ctx,
            egui_painter: EguiPainter::new(device, format, Some(DEPTH_FORMAT), sample_count),
            pending_free: Vec::new(),
        }
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    pub fn anti_aliasing(&self) -> AntiAliasing {
        self.aa
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if let Some(t) = &self.targets
            && t.width == width
            && t.height == height
        {
            return;
        }
        let attachment = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let depth = attachment("pivot depth", DEPTH_FORMAT);
        let msaa = (self.sample_count > 1).then(|| attachment("pivot msaa", self.format));
        self.targets = Some(Targets {
            width,
            height,
            depth,
            msaa,
        });
    }

    /// Uploads `frame` and records it into `target` (of the format given to [`Self::new`]), with
    /// the overlay of `snap`, a snapshot of `statics`' timeline. The caller submits `encoder`.
    pub fn draw_frame(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        (statics, snap): (&SceneStatics, &Snapshot),
        frame: &Frame,
    ) -> Result<(), RenderError> {
        let (width, height) = (frame.view.width, frame.view.height);
        if width == 0 || height == 0 {
            return Err(RenderError::InvalidOptions("empty target".into()));
        }
        self.ensure_targets(device, width, height);
        let prepared = self.prepare_frame((device, queue), statics, snap, frame)?;
        let targets = self
            .targets
            .as_ref()
            .ok_or_else(|| RenderError::Gpu("no targets".into()))?;
        {
            let (view, resolve) = match &targets.msaa {
                Some(m) => (m, Some(target)),
                None => (target, None),
            };
            let mut pass = begin_frame_pass(encoder, "pivot frame", view, resolve, &targets.depth);
            self.record(&mut pass, &prepared, [0, 0]);
        }
        self.egui_painter
            .free_textures(std::mem::take(&mut self.pending_free));
        Ok(())
    }

    /// The depth attachment that a pass given to [`Self::record`] needs, for a colour target of
    /// `width` x `height` (made once per size). The painter must have been made with one sample
    /// ([`AntiAliasing::Analytic`] or `Off`) to record into a pass of the caller's.
    pub fn depth_view(
        &mut self,
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<wgpu::TextureView, RenderError> {
        if self.sample_count != 1 {
            return Err(RenderError::InvalidOptions(
                "a frame recorded into a pass of the caller's needs one sample (no MSAA)".into(),
            ));
        }
        self.ensure_targets(device, width.max(1), height.max(1));
        self.targets
            .as_ref()
            .map(|t| t.depth.clone())
            .ok_or_else(|| RenderError::Gpu("no targets".into()))
    }

    /// The per-frame uniforms of `frame`.
    fn globals(&self, frame: &Frame) -> Globals {
        let cam = &frame.view.camera;
        let (width, height) = (frame.view.width, frame.view.height);
        let px = frame.view.pixels_per_point;
        let light_world = (Vec3::new(-0.45, -0.35, 0.0) + frame.grid_normal * 0.85).normalize();
        let light_view = cam.view.transform_vector3(light_world).normalize();
        // Tilt the light towards the viewer so the lit side faces the camera.
        let light_view = (light_view + Vec3::new(-0.3, 0.5, 0.9)).normalize();
        let mut flags = FrameFlags::empty();
        flags.set(
            FrameFlags::ORTHOGRAPHIC,
            frame.view.projection == Projection::Orthographic,
        );
        flags.set(FrameFlags::ANALYTIC_AA, self.aa != AntiAliasing::Off);
        Globals {
            view: cam.view.to_cols_array_2d(),
            proj: cam.proj.to_cols_array_2d(),
            view_proj: cam.view_proj().to_cols_array_2d(),
            eye: cam.eye.to_array(),
            flags,
            viewport: [
                width as f32,
                height as f32,
                1.0 / width as f32,
                1.0 / height as f32,
            ],
            light: [light_view.x, light_view.y, light_view.z, 3.0 * px],
            misc: [px, 0.0, 0.0, 0.0],
        }
    }

    /// Runs egui over the overlay of `frame` (on the CPU) and uploads its textures and meshes.
    fn prepare_overlay(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        statics: &SceneStatics,
        snap: &Snapshot,
        frame: &Frame,
    ) {
        let max_side = device.limits().max_texture_dimension_2d as usize;
        let out = overlay_meshes(&self.egui_ctx, max_side, (statics, snap), frame);
        let free = self
            .egui_painter
            .set_textures_delta(device, queue, out.textures);
        self.pending_free.extend(free);
        let (width, height) = (frame.view.width, frame.view.height);
        let ppp = out.pixels_per_point;
        self.egui_painter
            .upload(device, queue, &out.primitives, width, height, ppp);
    }

    /// Uploads `frame` (its instances, egui's overlay of `snap`, textures): what
    /// [`Self::record`] then draws. Textures that the previous frame's overlay no longer needs
    /// are freed first.
    pub fn prepare_frame(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        statics: &SceneStatics,
        snap: &Snapshot,
        frame: &Frame,
    ) -> Result<PreparedFrame, RenderError> {
        let (width, height) = (frame.view.width, frame.view.height);
        if width == 0 || height == 0 {
            return Err(RenderError::InvalidOptions("empty target".into()));
        }
        self.egui_painter
            .free_textures(std::mem::take(&mut self.pending_free));
        let globals = self.globals(frame);
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        let upload = |buf: &mut InstanceBuffer, bytes: &[u8]| buf.upload(device, queue, bytes);
        upload(&mut self.sphere_buf, bytemuck::cast_slice(&frame.spheres));
        upload(&mut self.ghost_buf, bytemuck::cast_slice(&frame.ghosts));
        upload(
            &mut self.line_buf,
            bytemuck::cast_slice(&frame.lines.segments),
        );
        upload(
            &mut self.grid_buf,
            bytemuck::cast_slice(&frame.grid.segments),
        );
        let cloud = self.cloud.prepare((device, queue), statics, frame);
        self.prepare_overlay((device, queue), statics, snap, frame);
        Ok(PreparedFrame {
            width,
            height,
            cloud,
            grid: frame.grid.len() as u32,
            spheres: frame.spheres.len() as u32,
            lines: frame.lines.len() as u32,
            ghosts: frame.ghosts.len() as u32,
        })
    }

    /// Draws the frame of the last [`Self::prepare_frame`] into `pass`, in the `width` x
    /// `height` rectangle at `origin` (pixels of the pass's target, which it must fit in). The
    /// pass has this painter's format and sample count and a depth attachment of
    /// [`Self::depth_view`]'s format, cleared to 1; its colour under the rectangle is painted
    /// over. The image inside the rectangle is the one [`Self::draw_frame`] makes of the same
    /// frame.
    pub fn record(&self, pass: &mut wgpu::RenderPass<'_>, frame: &PreparedFrame, origin: [u32; 2]) {
        let (w, h) = (frame.width, frame.height);
        pass.set_viewport(
            origin[0] as f32,
            origin[1] as f32,
            w as f32,
            h as f32,
            0.0,
            1.0,
        );
        pass.set_scissor_rect(origin[0], origin[1], w, h);
        if let Some([x, y, rw, rh]) = frame.cloud
            && rw > 0
            && rh > 0
        {
            pass.set_scissor_rect(origin[0] + x, origin[1] + y, rw, rh);
            self.cloud.record(pass);
            pass.set_scissor_rect(origin[0], origin[1], w, h);
        }
        pass.set_bind_group(0, &self.bind_group, &[]);
        let p = &self.pipelines;
        let spheres = if frame.cloud.is_some() {
            &p.spheres_over
        } else {
            &p.spheres
        };
        let draws = [
            (frame.grid, &p.lines, &self.grid_buf),
            (frame.spheres, spheres, &self.sphere_buf),
            (frame.lines, &p.lines, &self.line_buf),
            (frame.ghosts, &p.ghosts, &self.ghost_buf),
        ];
        for (n, pipeline, buf) in draws {
            if n > 0 {
                pass.set_pipeline(pipeline);
                pass.set_vertex_buffer(0, buf.buf.slice(..));
                pass.draw(0..4, 0..n);
            }
        }
        // The overlay, in the same pass (a second pass costs a framebuffer load and store).
        self.egui_painter.paint(pass, origin, w, h);
    }
}

/// What [`FramePainter::prepare_frame`] uploaded: the size of the view and its instance counts.
#[derive(Clone, Debug)]
pub struct PreparedFrame {
    width: u32,
    height: u32,
    /// A swarm's cloud was splatted: resolve it first, in this rectangle of the view.
    cloud: Option<[u32; 4]>,
    grid: u32,
    spheres: u32,
    lines: u32,
    ghosts: u32,
}

/// A render pass for a frame: colour cleared to the 3-D view's background (resolved into
/// `resolve` when the colour view is multisampled), depth cleared and discarded at the end. The
/// headless frame and the window use the same one.
pub fn begin_frame_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    resolve: Option<&wgpu::TextureView>,
    depth: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(background()),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The frame's clear colour (gamma-encoded, as the shaders write).
pub fn background() -> wgpu::Color {
    wgpu::Color {
        r: BACKGROUND[0],
        g: BACKGROUND[1],
        b: BACKGROUND[2],
        a: 1.0,
    }
}
