//! Errors of the GPU backend, as values.

use sph_core::SimError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpuError {
    /// No Vulkan adapter could be opened.
    #[error("no usable GPU adapter (Vulkan) was found; adapters seen: {}{}: install a Vulkan driver (for a machine without a GPU, Mesa lavapipe: package mesa-vulkan-drivers)",
        if .adapters.is_empty() { "none".to_string() } else { .adapters.join("; ") },
        .reason.as_ref().map(|r| format!(" ({r})")).unwrap_or_default())]
    NoAdapter { adapters: Vec<String>, reason: Option<String> },

    #[error("the GPU could not be opened on '{adapter}': {reason}")]
    Open { adapter: String, reason: String },

    /// A feature of the case this backend does not have.
    #[error("{0}")]
    Unsupported(String),

    /// The case does not fit the backend's limits.
    #[error("the case is too large for the gpu backend: {0}")]
    TooLarge(String),

    /// A shader or pipeline failed to build, or a command failed on the GPU.
    #[error("GPU failure in {what}: {reason}")]
    Failure { what: String, reason: String },

    /// What the CPU simulation would report (non-finite values, crushed walls, a bad dt, setup).
    #[error(transparent)]
    Simulation(#[from] SimError),

    #[error(
        "{removed} of {initial} fluid particles were removed ({:.2} %), more than max_removed_fraction = {limit}, at t = {time:.6} s",
        100.0 * (*removed as f64) / (*initial as f64).max(1.0)
    )]
    TooManyRemoved { removed: u64, initial: u64, limit: f64, time: f64 },
}
