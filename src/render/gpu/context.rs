//! The GPU layer's one context: instance, adapter, device and queue, with the backend chosen in
//! one place, shared by the headless renderer and the window. Also the one GPU readback.
//!
//! A window must create its surface from the context's instance before the adapter is chosen,
//! so the context is built in two steps:
//!
//! 1. [`GpuContext::instance`] makes the instance from a descriptor of the caller's (the
//!    window's carries its display handle), with the backends and flags of the project;
//! 2. the window creates its surface from that instance, then [`GpuContext::from_instance`]
//!    picks an adapter that can present to it and opens the device.
//!
//! Headless, [`GpuContext::new`] does both steps for each backend of the choice in turn.

use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};

use image::RgbaImage;

use super::backend::Backend;
use crate::render::error::RenderError;

/// What the renderer runs on, for logs and reports.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GpuInfo {
    /// "Vulkan" or "Gl".
    pub backend: String,
    /// e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub adapter: String,
    pub driver: String,
    /// The adapter is a software rasteriser (lavapipe, llvmpipe).
    pub software: bool,
}

impl std::fmt::Display for GpuInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} on {}", self.backend, self.adapter)?;
        if !self.driver.is_empty() {
            write!(f, " ({})", self.driver)?;
        }
        Ok(())
    }
}

/// A wgpu device and queue. Uncaptured device errors are collected instead of panicking.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: GpuInfo,
    errors: Arc<Mutex<Vec<String>>>,
}

/// Why one backend gave no device (for the message listing every backend tried).
enum Refusal {
    NoAdapter,
    Device { adapter: String, message: String },
}

/// Preference among adapters: Vulkan before GL, then a real GPU before the software rasterisers.
fn adapter_rank(a: &wgpu::Adapter) -> (u8, u8) {
    let i = a.get_info();
    let backend = u8::from(i.backend != wgpu::Backend::Vulkan);
    let device = match i.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    (backend, device)
}

fn gpu_info(a: &wgpu::AdapterInfo) -> GpuInfo {
    GpuInfo {
        backend: format!("{:?}", a.backend),
        adapter: a.name.clone(),
        driver: format!("{} {}", a.driver, a.driver_info).trim().to_string(),
        software: a.device_type == wgpu::DeviceType::Cpu,
    }
}

impl GpuContext {
    /// Step 1: the instance for `backend`, from `desc` (for a window, a descriptor with its
    /// display handle; headless, [`wgpu::InstanceDescriptor::new_without_display_handle`]).
    pub fn instance(mut desc: wgpu::InstanceDescriptor, backend: Backend) -> wgpu::Instance {
        desc.backends = backend.wgpu_backends();
        desc.flags = instance_flags();
        wgpu::Instance::new(desc)
    }

    /// Step 2: the best adapter of `instance` for `backend` (one that can present to
    /// `compatible_surface` where one is given) and its device.
    pub fn from_instance(
        instance: wgpu::Instance,
        backend: Backend,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        Self::open(instance, backend, compatible_surface).map_err(|r| match r {
            Refusal::NoAdapter => RenderError::NoAdapter {
                tried: backend.to_string(),
                details: String::new(),
            },
            Refusal::Device { adapter, message } => RenderError::Device { adapter, message },
        })
    }

    /// Opens the first adapter of the chosen backend(s). Headless: no surface is needed.
    pub fn new(choice: Backend) -> Result<Self, RenderError> {
        let mut details = String::new();
        for &backend in choice.tried() {
            let desc = wgpu::InstanceDescriptor::new_without_display_handle();
            match Self::open(Self::instance(desc, backend), backend, None) {
                Ok(ctx) => return Ok(ctx),
                Err(Refusal::NoAdapter) => details.push_str(&format!("; {backend}: no adapter")),
                Err(Refusal::Device { adapter, message }) => {
                    details.push_str(&format!(
                        "; {backend}: {adapter} refused a device: {message}"
                    ));
                    if choice != Backend::Auto {
                        return Err(RenderError::Device { adapter, message });
                    }
                }
            }
        }
        let tried: Vec<String> = choice.tried().iter().map(|b| b.to_string()).collect();
        Err(RenderError::NoAdapter {
            tried: tried.join(", "),
            details,
        })
    }

    fn open(
        instance: wgpu::Instance,
        backend: Backend,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, Refusal> {
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backend.wgpu_backends()));
        if let Some(s) = surface {
            adapters.retain(|a| a.is_surface_supported(s));
        }
        adapters.sort_by_key(adapter_rank);
        let adapter = adapters.into_iter().next().ok_or(Refusal::NoAdapter)?;
        let ainfo = adapter.get_info();
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let device_desc = wgpu::DeviceDescriptor {
            label: Some("pivot-render"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            memory_hints: wgpu::MemoryHints::Performance,
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&device_desc)).map_err(|e| {
                Refusal::Device {
                    adapter: ainfo.name.clone(),
                    message: e.to_string(),
                }
            })?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            info: gpu_info(&ainfo),
            errors,
        })
    }

    /// Returns (and clears) the device errors raised since the last call.
    pub fn take_errors(&self) -> Result<(), RenderError> {
        let mut v = match self.errors.lock() {
            Ok(v) => v,
            Err(p) => p.into_inner(),
        };
        if v.is_empty() {
            Ok(())
        } else {
            let msg = v.join("; ");
            v.clear();
            Err(RenderError::Gpu(msg))
        }
    }

    /// Largest texture side the device allows.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}

/// wgpu instance flags for every instance of the project (headless and window): validation in
/// debug builds only, since it costs time per draw call.
fn instance_flags() -> wgpu::InstanceFlags {
    if cfg!(debug_assertions) {
        wgpu::InstanceFlags::VALIDATION
    } else {
        wgpu::InstanceFlags::empty()
    }
}

/// A colour target of `width` x `height` in `format` that can be drawn into and copied from
/// (for a [`Readback`]): the headless renderer's targets and the window's screenshots.
pub fn copyable_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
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
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// A uniform buffer of `size` bytes at binding 0 of its own bind group, seen by `visibility`:
/// the buffer (written each frame), the group's layout (for the pipeline) and the group.
pub(crate) fn uniform_binding(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    visibility: wgpu::ShaderStages,
) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    (buffer, layout, group)
}

/// The one GPU readback: a buffer a texture of `width` x `height` is copied into (rows padded to
/// wgpu's alignment), mapped once the copy's submission is done, and read into an RGBA image.
/// Use: [`Self::copy_from`] on the encoder, submit, [`Self::start_map`], then [`Self::read_into`].
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    /// The texture is BGRA: swap to RGBA while copying out.
    bgra: bool,
    pending: Option<(
        wgpu::SubmissionIndex,
        Receiver<Result<(), wgpu::BufferAsyncError>>,
    )>,
}

impl Readback {
    /// A readback of `width` x `height` texels of `format` (8-bit RGBA or BGRA).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Self {
        let padded_row = (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pivot readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        Self {
            buffer,
            width,
            height,
            padded_row,
            bgra,
            pending: None,
        }
    }

    /// Records the copy of `texture`'s top-left `width` x `height` texels into the buffer.
    pub fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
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
    }

    /// Asks for the buffer to be mapped once submission `index` (the copy's) is done.
    pub fn start_map(&mut self, index: wgpu::SubmissionIndex) {
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.pending = Some((index, rx));
    }

    /// A copy is submitted and not read yet.
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Waits for the copy and drops it (after an error: the buffer is free again).
    pub fn discard(&mut self, device: &wgpu::Device) {
        if let Some((index, rx)) = self.pending.take() {
            let _ = device.poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            });
            if let Ok(Ok(())) = rx.try_recv() {
                self.buffer.unmap();
            }
        }
    }

    /// Waits for the copy and writes it into `img` (resized if needed), as RGBA.
    pub fn read_into(
        &mut self,
        device: &wgpu::Device,
        img: &mut RgbaImage,
    ) -> Result<(), RenderError> {
        let Some((index, rx)) = self.pending.take() else {
            return Err(RenderError::Gpu("this frame was already read back".into()));
        };
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let mapped = rx
            .recv()
            .map_err(|_| RenderError::Gpu("readback was dropped".into()))?;
        mapped.map_err(|e| RenderError::Gpu(format!("readback failed: {e}")))?;
        let copied = match self.buffer.get_mapped_range(..) {
            Ok(data) => {
                self.copy_rows(&data, img);
                Ok(())
            }
            Err(e) => Err(RenderError::Gpu(format!("readback failed: {e}"))),
        };
        self.buffer.unmap();
        copied
    }

    fn copy_rows(&self, data: &[u8], img: &mut RgbaImage) {
        let (w, h) = (self.width, self.height);
        if img.width() != w || img.height() != h {
            *img = RgbaImage::new(w, h);
        }
        let row = (w * 4) as usize;
        let out: &mut [u8] = img;
        for (y, dst) in out.chunks_exact_mut(row).enumerate() {
            let s = y * self.padded_row as usize;
            dst.copy_from_slice(&data[s..s + row]);
            if self.bgra {
                dst.chunks_exact_mut(4).for_each(|px| px.swap(0, 2));
            }
        }
    }
}
