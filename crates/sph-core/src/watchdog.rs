//! Run-time checks of every update: finite values, the density range, the domain and the
//! displacement per step. A fluid particle that fails a range check is flagged for removal (it
//! leaves at the next neighbour-grid rebuild, and is counted and logged); a non-finite value, or a
//! boundary particle out of range, stops the run with a [`SimError`](crate::error::SimError) naming the particle.
//! PHYSICS.md, "Particle exclusion".

use crate::params::{Dim, Params};

/// Why a fluid particle was removed.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RemovalReason {
    /// It left the simulation domain.
    OutOfDomain = 1,
    /// Its density left [rho_min, rho_max].
    Density = 2,
    /// It moved more than 0.9 of a neighbour cell (1.8 h) in one step.
    Displacement = 3,
}

impl RemovalReason {
    pub const ALL: [RemovalReason; 3] = [RemovalReason::OutOfDomain, RemovalReason::Density, RemovalReason::Displacement];

    pub fn from_code(c: u8) -> Option<Self> {
        match c {
            1 => Some(Self::OutOfDomain),
            2 => Some(Self::Density),
            3 => Some(Self::Displacement),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::OutOfDomain => "out_of_domain",
            Self::Density => "density_out_of_range",
            Self::Displacement => "displacement_per_step",
        }
    }
}

/// Flag of a particle whose state is not finite (an error, not a removal).
pub const NON_FINITE: u8 = 255;
/// Flag of a boundary particle whose density exceeds rho_max (an error).
pub const BOUNDARY_DENSITY: u8 = 254;

/// A removed fluid particle, as logged and written to the output.
#[derive(Clone, Debug, PartialEq)]
pub struct RemovedParticle {
    pub id: u32,
    pub object: u16,
    /// Time of the rebuild that removed it, s.
    pub time: f64,
    /// Last position, m.
    pub pos: [f64; 3],
    /// Last density, kg/m³.
    pub rho: f32,
    pub reason: RemovalReason,
}

/// The limits every update is checked against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    pub rho_min: f32,
    pub rho_max: f32,
    /// (0.9 · cell size)², m².
    pub max_step_displacement2: f64,
    pub two_d: bool,
}

impl Limits {
    pub fn new(p: &Params) -> Self {
        let s = &p.settings;
        Limits {
            domain_min: s.domain_min,
            domain_max: s.domain_max,
            rho_min: s.rho_min as f32,
            rho_max: s.rho_max as f32,
            max_step_displacement2: (0.9 * 2.0 * p.h).powi(2), // 0.9 of the kernel support
            two_d: p.dim == Dim::Two,
        }
    }

    /// 0 to keep a fluid particle, else a [`RemovalReason`] code or [`NON_FINITE`].
    #[inline(always)]
    pub fn check_fluid(&self, pos: [f64; 3], vel: [f32; 3], rho: f32, displacement2: f64) -> u8 {
        let finite = pos.iter().all(|v| v.is_finite()) && vel.iter().all(|v| v.is_finite()) && rho.is_finite();
        if !finite {
            return NON_FINITE;
        }
        let outside = |a: usize| pos[a] < self.domain_min[a] || pos[a] > self.domain_max[a];
        if outside(0) || outside(2) || (!self.two_d && outside(1)) {
            return RemovalReason::OutOfDomain as u8;
        }
        if rho < self.rho_min || rho > self.rho_max {
            return RemovalReason::Density as u8;
        }
        if displacement2 > self.max_step_displacement2 {
            return RemovalReason::Displacement as u8;
        }
        0
    }

    /// 0 for a sound boundary particle, else [`NON_FINITE`] or [`BOUNDARY_DENSITY`] (DBC only:
    /// an mDBC density is an extrapolation, kept in range by the mDBC pass).
    #[inline(always)]
    pub fn check_boundary(&self, rho: f32, wall_code: f32) -> u8 {
        if !rho.is_finite() {
            NON_FINITE
        } else if (wall_code == crate::boundary::code::DBC || wall_code == crate::boundary::code::FLOAT_DBC) && rho > self.rho_max {
            BOUNDARY_DENSITY
        } else {
            0
        }
    }
}
