//! A swarm's point cloud on the device: its positions at t = 0 and colours uploaded once per
//! cloud, splatted into a pixel buffer by a compute pass each frame (shaders/points.wgsl), then
//! written into the frame's pass with their depth (shaders/splat_resolve.wgsl).

use glam::Vec3;

use super::formats::DEPTH_FORMAT;
use crate::render::cpu::frame::Frame;
use crate::render::cpu::scene::SceneStatics;
use crate::render::cpu::style::wgsl_constants;

static POINTS_WGSL: &str = include_str!("../../../shaders/points.wgsl");
static RESOLVE_WGSL: &str = include_str!("../../../shaders/splat_resolve.wgsl");

/// Points per workgroup of the splat pass (`@workgroup_size` in shaders/points.wgsl).
const WORKGROUP: u32 = 64;
/// Size of the splat's uniforms: the matrix and four counts.
const UNIFORM_SIZE: u64 = 80;

/// A body's colour (sRGB, 0 to 1) as RGB565 bits, a little dimmer than a lit sphere so that the
/// detailed bodies stand out of the cloud.
pub(crate) fn rgb565(c: [f32; 3]) -> u32 {
    let q = |x: f32, max: f32| ((x * 0.82).clamp(0.0, 1.0) * max).round() as u32;
    (q(c[0], 31.0) << 11) | (q(c[1], 63.0) << 5) | q(c[2], 31.0)
}

/// One point as the splat pass reads it: position and colour bits.
fn point(p: Vec3, color: u32) -> [f32; 4] {
    [p.x, p.y, p.z, f32::from_bits(color)]
}

fn storage(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The splat's buffers of one size: points and pixels, and the bind groups that name them.
struct Buffers {
    points: wgpu::Buffer,
    points_len: u64,
    pixels: wgpu::Buffer,
    pixels_len: u64,
    compute: wgpu::BindGroup,
    resolve: wgpu::BindGroup,
}

/// The point cloud's pipelines and buffers.
pub(crate) struct CloudPainter {
    splat: wgpu::ComputePipeline,
    resolve: wgpu::RenderPipeline,
    compute_layout: wgpu::BindGroupLayout,
    resolve_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    buffers: Option<Buffers>,
    /// The cloud whose positions at t = 0 `points` holds (`None`: a frame's own positions).
    base_of: Option<u64>,
}

impl CloudPainter {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        use wgpu::BufferBindingType::{Storage, Uniform};
        use wgpu::ShaderStages as S;
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let compute_layout = layout(
            "pivot splat",
            &[
                entry(0, S::COMPUTE, Uniform),
                entry(1, S::COMPUTE, Storage { read_only: true }),
                entry(2, S::COMPUTE, Storage { read_only: false }),
            ],
        );
        let resolve_layout = layout(
            "pivot splat resolve",
            &[
                entry(0, S::FRAGMENT, Uniform),
                entry(1, S::FRAGMENT, Storage { read_only: true }),
            ],
        );
        let module = |label, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(format!("{}\n{src}", wgsl_constants()).into()),
            })
        };
        let pipeline_layout = |bgl: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("pivot splat"),
                bind_group_layouts: &[Some(bgl)],
                immediate_size: 0,
            })
        };
        let splat = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("splat"),
            layout: Some(&pipeline_layout(&compute_layout)),
            module: &module("points", POINTS_WGSL),
            entry_point: Some("cs_main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let resolve_module = module("splat resolve", RESOLVE_WGSL);
        let resolve = resolve_pipeline(
            device,
            (&pipeline_layout(&resolve_layout), &resolve_module),
            format,
            sample_count,
        );
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pivot splat"),
            size: UNIFORM_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        CloudPainter {
            splat,
            resolve,
            compute_layout,
            resolve_layout,
            uniform,
            buffers: None,
            base_of: None,
        }
    }

    /// Buffers for `points` points and a `width` x `height` view (kept while they fit).
    fn ensure(&mut self, device: &wgpu::Device, points: u64, (width, height): (u32, u32)) {
        let pixels_len = width as u64 * height as u64 * 4;
        let points_len = points * 16;
        if let Some(b) = &self.buffers
            && b.points_len >= points_len
            && b.pixels_len == pixels_len
        {
            return;
        }
        let points_len = points_len.next_power_of_two().max(256);
        let points = storage(device, "pivot cloud points", points_len);
        let pixels = storage(device, "pivot cloud pixels", pixels_len);
        let group = |layout, with_pixels: bool| {
            let mut entries = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: if with_pixels {
                        points.as_entire_binding()
                    } else {
                        pixels.as_entire_binding()
                    },
                },
            ];
            if with_pixels {
                entries.push(wgpu::BindGroupEntry {
                    binding: 2,
                    resource: pixels.as_entire_binding(),
                });
            }
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("pivot splat"),
                layout,
                entries: &entries,
            })
        };
        let compute = group(&self.compute_layout, true);
        let resolve = group(&self.resolve_layout, false);
        self.base_of = None;
        self.buffers = Some(Buffers {
            points,
            points_len,
            pixels,
            pixels_len,
            compute,
            resolve,
        });
    }

    /// Uploads what `frame`'s cloud needs and splats it (a submission of its own, before the
    /// frame's). Returns the rectangle of the view to resolve it in, if the frame has a cloud.
    pub(crate) fn prepare(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        statics: &SceneStatics,
        frame: &Frame,
    ) -> Option<[u32; 4]> {
        let cloud = frame.cloud.as_ref()?;
        let n = statics.start_pos.len().min(statics.colors.len());
        let (w, h) = (frame.view.width, frame.view.height);
        self.ensure(device, n as u64, (w, h));
        let b = self.buffers.as_ref()?;
        let upload = |ps: &[Vec3]| {
            let data: Vec<[f32; 4]> = ps
                .iter()
                .zip(&statics.colors)
                .map(|(p, c)| point(*p, rgb565(*c)))
                .collect();
            queue.write_buffer(&b.points, 0, bytemuck::cast_slice(&data));
        };
        let count = match &cloud.positions {
            Some(ps) => {
                upload(&ps[..ps.len().min(n)]);
                self.base_of = None;
                ps.len().min(n)
            }
            None => {
                if self.base_of != Some(cloud.id) {
                    upload(&statics.start_pos[..n]);
                    self.base_of = Some(cloud.id);
                }
                n
            }
        } as u32;
        let mvp = frame.view.camera.view_proj() * cloud.transform;
        let mut uniform = [0u32; 20];
        uniform[..16].copy_from_slice(bytemuck::cast_slice(&mvp.to_cols_array()));
        uniform[16..19].copy_from_slice(&[w, h, count]);
        queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&uniform));
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("pivot splat"),
        });
        enc.clear_buffer(&b.pixels, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("pivot splat"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.splat);
            pass.set_bind_group(0, &b.compute, &[]);
            pass.dispatch_workgroups(count.div_ceil(WORKGROUP).max(1), 1, 1);
        }
        queue.submit([enc.finish()]);
        Some(cloud.rect.unwrap_or([0, 0, w, h]))
    }

    /// Writes the splatted pixels into `pass` (its viewport: the frame's rectangle). The caller
    /// sets its own bind group 0 again afterwards.
    pub(crate) fn record(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(b) = &self.buffers {
            pass.set_pipeline(&self.resolve);
            pass.set_bind_group(0, &b.resolve, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// The resolve pass's pipeline: one full-viewport triangle that writes colour and depth.
fn resolve_pipeline(
    device: &wgpu::Device,
    (layout, module): (&wgpu::PipelineLayout, &wgpu::ShaderModule),
    format: wgpu::TextureFormat,
    sample_count: u32,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("splat resolve"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: sample_count,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
