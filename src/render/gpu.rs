//! Adapter and device selection, with a clear error when there is none.

use std::sync::{Arc, Mutex};

use super::{BackendChoice, RenderError};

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

fn backends_for(choice: BackendChoice) -> Vec<(wgpu::Backends, &'static str)> {
    match choice {
        BackendChoice::Gl => vec![(wgpu::Backends::GL, "gl")],
        BackendChoice::Vulkan => vec![(wgpu::Backends::VULKAN, "vulkan")],
        BackendChoice::Auto => vec![
            (wgpu::Backends::VULKAN, "vulkan"),
            (wgpu::Backends::GL, "gl"),
        ],
    }
}

impl GpuContext {
    /// Opens the first adapter of the chosen backend(s). Headless: no surface is needed.
    pub fn new(choice: BackendChoice) -> Result<Self, RenderError> {
        let mut tried = Vec::new();
        let mut details = String::new();
        for (backends, name) in backends_for(choice) {
            tried.push(name);
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = backends;
            desc.flags = instance_flags();
            let instance = wgpu::Instance::new(desc);
            let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
            // Prefer a real GPU where there is one, then the software rasterisers.
            adapters.sort_by_key(|a| match a.get_info().device_type {
                wgpu::DeviceType::DiscreteGpu => 0,
                wgpu::DeviceType::IntegratedGpu => 1,
                wgpu::DeviceType::VirtualGpu => 2,
                wgpu::DeviceType::Cpu => 3,
                wgpu::DeviceType::Other => 4,
            });
            let Some(adapter) = adapters.into_iter().next() else {
                details.push_str(&format!("\n  {name}: no adapter"));
                continue;
            };
            let ainfo = adapter.get_info();
            let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
            let device_desc = wgpu::DeviceDescriptor {
                label: Some("pivot-render"),
                required_features: wgpu::Features::empty(),
                required_limits: limits,
                memory_hints: wgpu::MemoryHints::Performance,
                ..Default::default()
            };
            match pollster::block_on(adapter.request_device(&device_desc)) {
                Ok((device, queue)) => {
                    let errors = Arc::new(Mutex::new(Vec::new()));
                    let sink = errors.clone();
                    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                        if let Ok(mut v) = sink.lock() {
                            v.push(e.to_string());
                        }
                    }));
                    let info = GpuInfo {
                        backend: format!("{:?}", ainfo.backend),
                        adapter: ainfo.name.clone(),
                        driver: format!("{} {}", ainfo.driver, ainfo.driver_info)
                            .trim()
                            .to_string(),
                        software: ainfo.device_type == wgpu::DeviceType::Cpu,
                    };
                    return Ok(Self {
                        instance,
                        adapter,
                        device,
                        queue,
                        info,
                        errors,
                    });
                }
                Err(e) => {
                    details.push_str(&format!("\n  {name}: {} refused a device: {e}", ainfo.name));
                    if choice != BackendChoice::Auto {
                        return Err(RenderError::Device {
                            adapter: ainfo.name,
                            message: e.to_string(),
                        });
                    }
                }
            }
        }
        Err(RenderError::NoAdapter {
            tried: tried.join(", "),
            details,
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
pub fn instance_flags() -> wgpu::InstanceFlags {
    if cfg!(debug_assertions) {
        wgpu::InstanceFlags::VALIDATION
    } else {
        wgpu::InstanceFlags::empty()
    }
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
