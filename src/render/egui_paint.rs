//! Draws egui's tessellated output (meshes and textures) with a minimal wgpu pipeline, inside
//! the frame's render pass. Equivalent to egui-wgpu's renderer for what the overlay uses
//! (meshes, the font atlas, clip rectangles), but several times cheaper on a software
//! rasteriser, where egui-wgpu's fragment shader costs ~100 ns a pixel.

use std::collections::HashMap;

use egui::epaint::{self, ClippedPrimitive, Primitive, TextureId, Vertex};
use wgpu::util::DeviceExt;

static OVERLAY_WGSL: &str = include_str!("../../shaders/overlay.wgsl");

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

impl EguiPainter {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("overlay"),
            source: wgpu::ShaderSource::Wgsl(OVERLAY_WGSL.into()),
        });
        let screen = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("overlay screen"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let screen_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay screen"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let screen_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay screen"),
            layout: &screen_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: screen.as_entire_binding(),
            }],
        });
        let tex_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay"),
            bind_group_layouts: &[Some(&screen_layout), Some(&tex_layout)],
            immediate_size: 0,
        });
        let attrs = [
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
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("overlay"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: depth_format,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    // egui's colours are premultiplied.
                    blend: Some(wgpu::BlendState {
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
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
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
            pipeline,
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

    /// Applies egui's texture changes that come before painting.
    pub(crate) fn set_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        set: Vec<(TextureId, epaint::ImageDelta)>,
    ) {
        for (id, delta) in set {
            let epaint::ImageData::Color(img) = &delta.image;
            let [w, h] = img.resolution();
            let (w, h) = (w as u32, h as u32);
            if w == 0 || h == 0 {
                continue;
            }
            let bytes: &[u8] = bytemuck::cast_slice(img.pixels());
            let origin = match delta.pos {
                Some([x, y]) => {
                    // A patch of an existing texture.
                    let Some(t) = self.textures.get(&id) else {
                        continue;
                    };
                    if x as u32 + w > t.size[0] || y as u32 + h > t.size[1] {
                        continue;
                    }
                    wgpu::Origin3d {
                        x: x as u32,
                        y: y as u32,
                        z: 0,
                    }
                }
                None => {
                    let texture = device.create_texture_with_data(
                        queue,
                        &wgpu::TextureDescriptor {
                            label: Some("egui texture"),
                            size: wgpu::Extent3d {
                                width: w,
                                height: h,
                                depth_or_array_layers: 1,
                            },
                            mip_level_count: 1,
                            sample_count: 1,
                            dimension: wgpu::TextureDimension::D2,
                            format: wgpu::TextureFormat::Rgba8Unorm,
                            usage: wgpu::TextureUsages::TEXTURE_BINDING
                                | wgpu::TextureUsages::COPY_DST,
                            view_formats: &[],
                        },
                        wgpu::util::TextureDataOrder::LayerMajor,
                        bytes,
                    );
                    let view = texture.create_view(&Default::default());
                    let sampler = if delta.options.magnification
                        == epaint::textures::TextureFilter::Nearest
                    {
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
                    self.textures.insert(
                        id,
                        Tex {
                            texture,
                            bind_group,
                            size: [w, h],
                        },
                    );
                    continue;
                }
            };
            if let Some(t) = self.textures.get(&id) {
                queue.write_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: &t.texture,
                        mip_level: 0,
                        origin,
                        aspect: wgpu::TextureAspect::All,
                    },
                    bytes,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(4 * w),
                        rows_per_image: Some(h),
                    },
                    wgpu::Extent3d {
                        width: w,
                        height: h,
                        depth_or_array_layers: 1,
                    },
                );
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
        let put = |slot: &mut Option<(wgpu::Buffer, u64)>,
                   bytes: &[u8],
                   usage: wgpu::BufferUsages,
                   label: &str| {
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

    /// Draws the last upload into `pass` (whose target is `width` x `height`).
    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>, width: u32, height: u32) {
        let (Some((vb, _)), Some((ib, _))) = (&self.vertices, &self.indices) else {
            return;
        };
        if self.draws.is_empty() {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.screen_bg, &[]);
        pass.set_vertex_buffer(0, vb.slice(..));
        pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
        for (clip, range, base, tex) in &self.draws {
            let Some(t) = self.textures.get(tex) else {
                continue;
            };
            pass.set_scissor_rect(clip[0], clip[1], clip[2], clip[3]);
            pass.set_bind_group(1, &t.bind_group, &[]);
            pass.draw_indexed(range.clone(), *base, 0..1);
        }
        pass.set_scissor_rect(0, 0, width, height);
    }
}
