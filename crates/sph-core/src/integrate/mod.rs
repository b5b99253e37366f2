//! Time integration: the symplectic predictor–corrector (default), Verlet, and the variable
//! time step.
pub mod symplectic;
pub mod timestep;
pub mod verlet;

use crate::particles::ParticleKind;

/// What an update pass needs besides the arrays.
#[derive(Clone, Copy, Debug)]
pub struct UpdateConstants {
    /// Gravity, m/s².
    pub gravity: [f32; 3],
    /// ρ0, kg/m³, the DBC density clamp.
    pub rho0: f32,
}

#[inline(always)]
pub(crate) fn is_fluid(k: ParticleKind) -> bool {
    k == ParticleKind::Fluid
}

/// The density after an update: fluid takes `new`; a DBC wall or body `new` clamped to ρ0
/// (`boundary/dbc.rs`); an mDBC wall or body keeps what the mDBC pass gave it.
#[inline(always)]
pub(crate) fn update_density(kind: ParticleKind, wall_code: f32, old: f32, new: f32, rho0: f32) -> f32 {
    use crate::boundary::code;
    if is_fluid(kind) {
        new
    } else if wall_code == code::DBC || wall_code == code::FLOAT_DBC {
        crate::boundary::dbc::clamp_density(new, rho0)
    } else {
        old
    }
}
