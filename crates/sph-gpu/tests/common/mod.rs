//! Shared by the GPU tests: the device (a test fails, with the adapters seen, when there is
//! none — CI runs on Mesa lavapipe) and a small random generator.
#![allow(dead_code)]

use sph_gpu::GpuContext;

pub fn context() -> GpuContext {
    match GpuContext::new() {
        Ok(c) => c,
        Err(e) => panic!("these tests need a Vulkan adapter (lavapipe will do): {e}"),
    }
}

pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    pub fn below(&mut self, n: u32) -> u32 {
        (self.next_u64() % n as u64) as u32
    }

    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
