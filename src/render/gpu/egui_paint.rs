//! Draws egui's tessellated output (meshes and textures) with a minimal wgpu pipeline, inside
//! a render pass of the caller's: the headless frame's overlay and the viewer window's panels.
//! Equivalent to egui-wgpu's renderer for what the project uses (meshes, the font atlas and any
//! other egui texture, clip rectangles, gamma or sRGB targets), but several times cheaper on a
//! software rasteriser, where egui-wgpu's fragment shader costs ~100 ns a pixel.

use std::collections::HashMap;

use egui::epaint::{self, ClippedPrimitive, Primitive, TextureId, Vertex};
use wgpu::util::DeviceExt;

static OVERLAY_WGSL: &str = include_str!("../../../shaders/overlay.wgsl");

struct Tex {
    texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
    size: [u32; 2],
}

pub(crate) struct EguiPainter {
    pipeline: wgpu::RenderPipeline,
    screen: wgpu::Buffer,
    screen_bg: wgpu::BindGroup,
    tex_layout: wgpu::BindGroupLayout,
    linear: wgpu::Sampler,
    nearest: wgpu::Sampler,
    textures: HashMap<TextureId, Tex>,
    vertices: Option<(wgpu::Buffer, u64)>,
    indices: Option<(wgpu::Buffer, u64)>,
    /// (clip rect in pixels, index range, base vertex, texture) per mesh of the last upload.
    draws: Vec<([u32; 4], std::ops::Range<u32>, i32, TextureId)>,
}

/// Blending of egui's premultiplied colours.
const PREMULTIPLIED: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// Where egui's vertex fields are.
const VERTEX_ATTRS: [wgpu::VertexAttribute; 3] = [
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x2,
        offset: std::mem::offset_of!(Vertex, pos) as u64,
        shader_location: 0,
    },
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x2,
        offset: std::mem::offset_of!(Vertex, uv) as u64,
        shader_location: 1,
    },
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Unorm8x4,
        offset: std::mem::offset_of!(Vertex, color) as u64,
        shader_location: 2,
    },
];

/// The layout of a texture's bind group: the texture and its sampler.
fn texture_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("overlay texture"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    })
}

/// The colour target and depth attachment a painter draws with.
struct PassFormat {
    format: wgpu::TextureFormat,
    depth_format: Option<wgpu::TextureFormat>,
    sample_count: u32,
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    pass: &PassFormat,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("overlay"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRS,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: pass.depth_format.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: pass.sample_count,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(if pass.format.is_srgb() {
                "fs_main_srgb"
            } else {
                "fs_main"
            }),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: pass.format,
                blend: Some(PREMULTIPLIED),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Writes `bytes` into the buffer of `slot`, made anew (a power of two, with `usage`) when it is
/// missing or too small.
fn write_growing(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    slot: &mut Option<(wgpu::Buffer, u64)>,
    (bytes, usage, label): (&[u8], wgpu::BufferUsages, &str),
) {
    let need = (bytes.len() as u64).max(4).next_multiple_of(4);
    match slot {
        Some((b, cap)) if *cap >= need => queue.write_buffer(b, 0, bytes),
        _ => {
            let cap = need.next_power_of_two();
            let b = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: cap,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            queue.write_buffer(&b, 0, bytes);
            *slot = Some((b, cap));
        }
    }
}

fn extent(w: u32, h: u32) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    }
}

impl EguiPainter {
    /// A painter for passes whose colour target has `format` (an sRGB format gets linear output,
    /// as egui's colours are gamma-encoded), with a depth attachment of `depth_format` (never
    /// tested nor written) or none, and `sample_count` samples.
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth_format: Option<wgpu::TextureFormat>,
        sample_count: u32,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("overlay"),
            source: wgpu::ShaderSource::Wgsl(OVERLAY_WGSL.into()),
        });
        let (screen, screen_layout, screen_bg) = super::context::uniform_binding(
            device,
            "overlay screen",
            16,
            wgpu::ShaderStages::VERTEX,
        );
        let tex_layout = texture_layout(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay"),
            bind_group_layouts: &[Some(&screen_layout), Some(&tex_layout)],
            immediate_size: 0,
        });
        let pass = PassFormat {
            format,
            depth_format,
            sample_count,
        };
        let sampler = |f: wgpu::FilterMode| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("overlay"),
                mag_filter: f,
                min_filter: f,
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                ..Default::default()
            })
        };
        Self {
            pipeline: pipeline(device, &layout, &module, &pass),
            screen,
            screen_bg,
            tex_layout,
            linear: sampler(wgpu::FilterMode::Linear),
            nearest: sampler(wgpu::FilterMode::Nearest),
            textures: HashMap::new(),
            vertices: None,
            indices: None,
            draws: Vec::new(),
        }
    }

    /// The one path for egui's texture changes of a frame: applies the textures it sets (before
    /// painting) and returns the ones it frees, to be given to [`Self::free_textures`] once the
    /// frame is painted.
    pub fn set_textures_delta(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mut delta: epaint::textures::TexturesDelta,
    ) -> Vec<TextureId> {
        let set = std::mem::take(&mut delta.set)
            .into_iter()
            .flat_map(|(id, deltas)| deltas.into_iter().map(move |d| (id, d)))
            .collect();
        self.set_textures(device, queue, set);
        std::mem::take(&mut delta.free).into_iter().collect()
    }

    /// A new texture `id` holding `delta`'s whole image.
    fn create_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &epaint::ImageDelta,
    ) {
        let epaint::ImageData::Color(img) = &delta.image;
        let [w, h] = img.resolution().map(|v| v as u32);
        let texture = device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("egui texture"),
                size: extent(w, h),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(img.pixels()),
        );
        let view = texture.create_view(&Default::default());
        let sampler = if delta.options.magnification == epaint::textures::TextureFilter::Nearest {
            &self.nearest
        } else {
            &self.linear
        };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("egui texture"),
            layout: &self.tex_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        });
        let tex = Tex {
            texture,
            bind_group,
            size: [w, h],
        };
        self.textures.insert(id, tex);
    }

    /// Writes `delta`'s image at `[x, y]` of texture `id` (a patch that must fit in it).
    fn patch_texture(
        &self,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &epaint::ImageDelta,
        [x, y]: [u32; 2],
    ) {
        let epaint::ImageData::Color(img) = &delta.image;
        let [w, h] = img.resolution().map(|v| v as u32);
        let Some(t) = self.textures.get(&id) else {
            return;
        };
        if x + w > t.size[0] || y + h > t.size[1] {
            return;
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &t.texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(img.pixels()),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            extent(w, h),
        );
    }

    /// Applies egui's texture changes that come before painting.
    fn set_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        set: Vec<(TextureId, epaint::ImageDelta)>,
    ) {
        for (id, delta) in set {
            let epaint::ImageData::Color(img) = &delta.image;
            let [w, h] = img.resolution();
            if w == 0 || h == 0 {
                continue;
            }
            match delta.pos {
                Some([x, y]) => self.patch_texture(queue, id, &delta, [x as u32, y as u32]),
                None => self.create_texture(device, queue, id, &delta),
            }
        }
    }

    /// Frees the textures egui no longer needs (after painting).
    pub(crate) fn free_textures(&mut self, free: impl IntoIterator<Item = TextureId>) {
        for id in free {
            self.textures.remove(&id);
        }
    }

    /// Uploads the meshes of `prims` for a `width` x `height` target.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prims: &[ClippedPrimitive],
        width: u32,
        height: u32,
        ppp: f32,
    ) {
        self.draws.clear();
        let size = [width as f32 / ppp, height as f32 / ppp, 0.0, 0.0];
        queue.write_buffer(&self.screen, 0, bytemuck::cast_slice(&size));
        let mut verts: Vec<Vertex> = Vec::new();
        let mut idx: Vec<u32> = Vec::new();
        for p in prims {
            let Primitive::Mesh(m) = &p.primitive else {
                continue;
            };
            if m.indices.is_empty() || m.vertices.is_empty() {
                continue;
            }
            let r = p.clip_rect;
            let x0 = (r.min.x * ppp).round().clamp(0.0, width as f32) as u32;
            let y0 = (r.min.y * ppp).round().clamp(0.0, height as f32) as u32;
            let x1 = (r.max.x * ppp).round().clamp(0.0, width as f32) as u32;
            let y1 = (r.max.y * ppp).round().clamp(0.0, height as f32) as u32;
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            let base = verts.len() as i32;
            let start = idx.len() as u32;
            verts.extend_from_slice(&m.vertices);
            idx.extend_from_slice(&m.indices);
            self.draws.push((
                [x0, y0, x1 - x0, y1 - y0],
                start..idx.len() as u32,
                base,
                m.texture_id,
            ));
        }
        let put = |slot: &mut Option<(wgpu::Buffer, u64)>, bytes: &[u8], usage, label| {
            write_growing(device, queue, slot, (bytes, usage, label));
        };
        if !verts.is_empty() {
            put(
                &mut self.vertices,
                bytemuck::cast_slice(&verts),
                wgpu::BufferUsages::VERTEX,
                "overlay vertices",
            );
            put(
                &mut self.indices,
                bytemuck::cast_slice(&idx),
                wgpu::BufferUsages::INDEX,
                "overlay indices",
            );
        }
    }

    /// Draws the last upload (made for `width` x `height`) into the rectangle of that size at
    /// `origin` of `pass`'s target: sets the viewport there and leaves the scissor on it.
    pub(crate) fn paint(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        origin: [u32; 2],
        width: u32,
        height: u32,
    ) {
        let (Some((vb, _)), Some((ib, _))) = (&self.vertices, &self.indices) else {
            return;
        };
        if self.draws.is_empty() {
            return;
        }
        let [ox, oy] = origin;
        pass.set_viewport(ox as f32, oy as f32, width as f32, height as f32, 0.0, 1.0);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.screen_bg, &[]);
        pass.set_vertex_buffer(0, vb.slice(..));
        pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
        for (clip, range, base, tex) in &self.draws {
            let Some(t) = self.textures.get(tex) else {
                continue;
            };
            pass.set_scissor_rect(ox + clip[0], oy + clip[1], clip[2], clip[3]);
            pass.set_bind_group(1, &t.bind_group, &[]);
            pass.draw_indexed(range.clone(), *base, 0..1);
        }
        pass.set_scissor_rect(ox, oy, width, height);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::gpu::backend::Backend;
    use crate::render::gpu::context::{GpuContext, Readback, copyable_target};

    /// Paints `full` into a `w` x `h` target of `format` cleared to black; returns the image.
    fn paint_into(
        gpu: &GpuContext,
        format: wgpu::TextureFormat,
        ctx: &egui::Context,
        full: egui::FullOutput,
        (w, h): (u32, u32),
    ) -> image::RgbaImage {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let mut p = EguiPainter::new(device, format, None, 1);
        let free = p.set_textures_delta(device, queue, full.textures_delta);
        let prims = ctx.tessellate(full.shapes, full.pixels_per_point);
        p.upload(device, queue, &prims, w, h, full.pixels_per_point);
        let tex = copyable_target(device, "egui test", (w, h), format);
        let view = tex.create_view(&Default::default());
        let mut readback = Readback::new(device, w, h, format);
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            p.paint(&mut pass, [0, 0], w, h);
        }
        readback.copy_from(&mut enc, &tex);
        readback.start_map(queue.submit([enc.finish()]));
        let mut img = image::RgbaImage::new(1, 1);
        readback.read_into(device, &mut img).unwrap();
        let n = p.textures.len();
        p.free_textures(free);
        assert!(p.textures.len() <= n);
        img
    }

    #[test]
    fn gamma_and_srgb_targets_show_the_same_colours_inside_the_clip() {
        let gpu = GpuContext::new(Backend::Gl).expect("a GL adapter (llvmpipe)");
        let (w, h) = (64u32, 32u32);
        let ctx = egui::Context::default();
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w as f32, h as f32),
            )),
            ..Default::default()
        };
        let full = ctx.run_pass(raw, |ctx| {
            // A rectangle over the whole target, clipped to its left half.
            let clip = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(32.0, 32.0));
            let painter = ctx
                .layer_painter(egui::LayerId::background())
                .with_clip_rect(clip);
            painter.rect_filled(
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(64.0, 32.0)),
                0.0,
                egui::Color32::from_rgb(200, 100, 30),
            );
        });
        for format in [
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        ] {
            let img = paint_into(&gpu, format, &ctx, full.clone(), (w, h));
            let px = |x: u32, y: u32| &img.get_pixel(x, y).0[..3];
            // Inside the clip: egui's gamma colour, whatever the target's encoding.
            for c in px(10, 16).iter().zip([200u8, 100, 30]) {
                assert!(
                    (*c.0 as i32 - c.1 as i32).abs() <= 1,
                    "{format:?}: {:?}",
                    px(10, 16)
                );
            }
            // Outside the clip (the scissor rectangle): untouched.
            assert_eq!(px(50, 16), [0, 0, 0], "{format:?}");
        }
    }
}
