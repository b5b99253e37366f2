//! The wgpu setup: a Vulkan adapter (a GPU, or Mesa lavapipe on a machine without one) opened
//! with the adapter's own limits (WebGPU's defaults are far too small for particle buffers).

use crate::error::GpuError;

pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
}

impl GpuContext {
    /// Open the first Vulkan adapter (high-performance preference). Fails with the list of the
    /// adapters seen when none can be used.
    pub fn new() -> Result<Self, GpuError> {
        pollster::block_on(Self::open())
    }

    async fn open() -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        };
        let adapter = match instance.request_adapter(&options).await {
            Ok(a) => a,
            Err(e) => {
                // What there is on the other backends, for the message.
                let mut all = wgpu::InstanceDescriptor::new_without_display_handle();
                all.backends = wgpu::Backends::all();
                let seen = wgpu::Instance::new(all)
                    .enumerate_adapters(wgpu::Backends::all())
                    .await
                    .iter()
                    .map(|a| {
                        let i = a.get_info();
                        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
                    })
                    .collect();
                return Err(GpuError::NoAdapter { adapters: seen, reason: Some(e.to_string()) });
            }
        };
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("sph-gpu"),
                required_features: wgpu::Features::empty(),
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Open { adapter: info.name.clone(), reason: e.to_string() })?;
        Ok(GpuContext { device, queue, info, limits })
    }

    /// "name (backend, device type)".
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?}, driver {} {})", self.info.name, self.info.backend, self.info.device_type, self.info.driver, self.info.driver_info)
    }

    /// Block until the queue is idle.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
            .map(|_| ())
            .map_err(|e| GpuError::Failure { what: "queue poll".into(), reason: e.to_string() })
    }

    /// Copy `size` bytes of `buffer` from `offset` back to the host (blocking).
    pub fn read(&self, buffer: &wgpu::Buffer, offset: u64, size: u64) -> Result<Vec<u8>, GpuError> {
        let padded = size.div_ceil(8) * 8;
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded.max(8),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        enc.copy_buffer_to_buffer(buffer, offset, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let mut out = self.map_read(&staging)?;
        out.truncate(size as usize);
        Ok(out)
    }

    /// Map a MAP_READ buffer whose copies were submitted, and copy its bytes out.
    pub fn map_read(&self, staging: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        let fail = |reason: String| GpuError::Failure { what: "buffer readback".into(), reason };
        rx.recv().map_err(|e| fail(e.to_string()))?.map_err(|e| fail(e.to_string()))?;
        let bytes = {
            let view = staging.get_mapped_range(..).map_err(|e| fail(e.to_string()))?;
            view.to_vec()
        };
        staging.unmap();
        Ok(bytes)
    }
}
