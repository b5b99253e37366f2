//! Particle storage: one array per quantity (structure of arrays), reordered by cell at every
//! neighbour-grid rebuild.
//!
//! Positions are `f64`; everything else is `f32`. Why: a 30 m flume at dp = 0.005 m, integrated in
//! f32, would round every displacement v·dt ≈ 3·10⁻⁵ m to the f32 spacing at 30 m (1.9·10⁻⁶ m),
//! a 6 % error per step that accumulates. The pair loop never sees these `f64` positions: at every
//! rebuild each particle gets an `f32` position relative to the corner of its own cell (at most
//! 2h ≈ 0.02 m, resolved to ~2·10⁻⁹ m), and a pair's distance is that difference plus the exact
//! offset between the two cells, so pair physics keeps the same precision anywhere in the domain.

use crate::reorder::{PermuteScratch, Reorder};
use crate::soa::Soa3;

/// What a particle is.
#[repr(u8)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ParticleKind {
    #[default]
    Fluid = 0,
    /// A wall or obstacle particle (fixed, or moved by a prescribed motion).
    Boundary = 1,
    /// A particle of a floating rigid body (moved by the body dynamics, `bodies.rs`).
    Floating = 2,
}

impl ParticleKind {
    /// A wall, obstacle or body particle: not integrated by the SPH integrator.
    #[inline(always)]
    pub fn is_solid(self) -> bool {
        self != ParticleKind::Fluid
    }
}

/// Persistent state of all particles, in the current (cell-sorted) order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Stable identity, the index at creation.
    pub id: Vec<u32>,
    pub kind: Vec<ParticleKind>,
    /// Index of the case object (fluid block, wall, obstacle) the particle was generated from.
    pub object: Vec<u16>,
    /// Position, m.
    pub pos: Soa3<f64>,
    /// Velocity, m/s.
    pub vel: Soa3<f32>,
    /// Density, kg/m³.
    pub rho: Vec<f32>,
}

impl Particles {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            id: Vec::with_capacity(n),
            kind: Vec::with_capacity(n),
            object: Vec::with_capacity(n),
            pos: Soa3::with_capacity(n),
            vel: Soa3::with_capacity(n),
            rho: Vec::with_capacity(n),
        }
    }

    /// Append a particle; its id is its index at creation.
    pub fn push(&mut self, kind: ParticleKind, object: u16, pos: [f64; 3], vel: [f32; 3], rho: f32) {
        self.id.push(self.id.len() as u32);
        self.kind.push(kind);
        self.object.push(object);
        self.pos.push(pos);
        self.vel.push(vel);
        self.rho.push(rho);
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn count(&self, kind: ParticleKind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Reorder every array by a rebuild's reordering (new index `i` holds old index `perm[i]`;
    /// the tail after `perm.len()` is dropped).
    pub(crate) fn permute(&mut self, r: &Reorder, s: &mut PermuteScratch) {
        r.apply(&mut self.id, &mut s.u32s);
        r.apply(&mut self.kind, &mut s.kinds);
        r.apply(&mut self.object, &mut s.u16s);
        r.apply_soa3(&mut self.pos, &mut s.f64s);
        r.apply_soa3(&mut self.vel, &mut s.f32s);
        r.apply(&mut self.rho, &mut s.f32s);
    }
}
