//! Penetration control for the mDBC v2 walls (DualSPHysics 5.4, `NoPenetration = 1` with
//! `SlipMode` no-slip or free-slip; its `ComputeNoPenVel` and the `MDBC2_NoPen` branch of the
//! fluid interaction and of the symplectic corrector).
//!
//! The v2 walls push the fluid back by pressure only; a fast, thin layer can reach the wall
//! surface before the pressure builds (the Lobovsky dam break at H/120 lost 14 particles
//! through the floor with two wall layers, `docs/validation-mdbc.md`). This pass looks, for each
//! fluid particle a at the corrector's stage (state n+½), at the first-layer particles b of
//! fixed or moving v2 walls with |r_ab| < 1.25 dp, r_ab = x_a − x_b, whose ghost vector g_b
//! (`geometry::WallVectors`, rotated with its object) satisfies |g_b| < 1.75 dp, and for which a
//! is within a quarter dp of the wall surface or beyond it: n·r_ab < 0.75 |g_b|, n = g_b/|g_b|.
//! For every axis k with |n_k| > 10⁻⁶ along which a approaches the wall, (v_a,k − w_b,k)·n_k < 0
//! (w_b the wall's own velocity, not the velocity mDBC shows the fluid), it adds
//!
//! ```text
//! Δv_k += −2 (v_a,k − w_b,k) n_k²
//! ```
//!
//! and the correction is the mean over those wall particles. The corrector then sets, along
//! each corrected axis, v^{n+1}_k = v^n_k + Δv_k and x^{n+1}_k = x^n_k + dt·v^{n+1}_k instead of
//! the symplectic update: on a flat wall the approaching normal velocity is reflected.
//!
//! The factor 2 is what DualSPHysics' `factor = 3 − 4·max(|r_k/n_k|, 0.25)` gives whenever
//! |r_k| ≤ 0.25 m·|n_k| — that expression mixes metres with a pure number, so at laboratory
//! scale (|r_ab| < 1.25 dp, dp of millimetres) it is 2 for every component that matters; the
//! factor is kept constant here so that the result does not depend on the unit of length.
//! Two more departures: DualSPHysics keeps an axis's correction from an earlier step when only
//! another axis is corrected now (here every axis not corrected now is left alone), and its
//! `|n_k| > 0.001·dp` threshold compares a unit-vector component with a length (here 10⁻⁶).

use super::motion::Pose;
use super::{BoundaryCondition, RestFrame, Slip};
use crate::neighbours::CellGrid;
use crate::particles::{ParticleKind, Particles};
use crate::soa::Soa3;
use rayon::prelude::*;

/// Which objects the pass acts against, and its distances.
#[derive(Clone, Debug)]
pub struct NoPenetrationConstants {
    /// Per object: a fixed or moving (not floating) mDBC wall in a v2 mode.
    pub active: Vec<bool>,
    /// (1.25 dp)², m².
    pub reach2: f32,
    /// 1.75 dp, m: longer ghost vectors belong to deeper layers.
    pub first_layer: f32,
}

impl NoPenetrationConstants {
    /// `None` when no object is a v2 wall (the pass would never act).
    pub fn new(dp: f64, kinds: &[ParticleKind], conditions: &[BoundaryCondition]) -> Option<Self> {
        let active: Vec<bool> = kinds
            .iter()
            .zip(conditions)
            .map(|(k, c)| *k == ParticleKind::Boundary && matches!(c, BoundaryCondition::Mdbc(Slip::NoSlip | Slip::FreeSlip)))
            .collect();
        active.iter().any(|&a| a).then(|| NoPenetrationConstants { active, reach2: (1.25 * dp as f32).powi(2), first_layer: 1.75 * dp as f32 })
    }
}

/// What the pass reads (sorted order).
pub struct NoPenetrationInput<'a> {
    pub grid: &'a CellGrid,
    pub particles: &'a Particles,
    pub rest: &'a RestFrame,
    /// Pose of each object now.
    pub poses: &'a [Pose],
}

/// The correction of each particle (sorted order): bit k of `axes` is set when axis k is
/// corrected, `dv` the velocity correction Δv, m/s (zero along the other axes).
#[derive(Clone, Debug, Default)]
pub struct NoPenetration {
    pub dv: Soa3<f32>,
    pub axes: Vec<u8>,
}

impl NoPenetration {
    pub fn memory_bytes(&self) -> usize {
        4 * 3 * self.dv.x.capacity() + self.axes.capacity()
    }

    /// Number of particles with at least one corrected axis.
    pub fn corrected(&self) -> usize {
        self.axes.iter().filter(|&&a| a != 0).count()
    }
}

const CHUNK: usize = 256;

/// Run the pass over every fluid particle.
pub fn compute(c: &NoPenetrationConstants, inp: &NoPenetrationInput, out: &mut NoPenetration) {
    let n = inp.particles.len();
    out.dv.resize(n, [0.0; 3]);
    out.axes.resize(n, 0);
    let (dx, dy, dz) = out.dv.split_mut();
    dx.par_chunks_mut(CHUNK)
        .zip(dy.par_chunks_mut(CHUNK))
        .zip(dz.par_chunks_mut(CHUNK))
        .zip(out.axes.par_chunks_mut(CHUNK))
        .enumerate()
        .with_max_len(1)
        .for_each(|(chunk, (((dx, dy), dz), axes))| {
            for k in 0..axes.len() {
                let a = chunk * CHUNK + k;
                let (dv, bits) = if inp.particles.kind[a] == ParticleKind::Fluid { particle(c, inp, a) } else { ([0.0; 3], 0) };
                (dx[k], dy[k], dz[k], axes[k]) = (dv[0], dv[1], dv[2], bits);
            }
        });
}

/// The correction of fluid particle `a`.
#[inline]
fn particle(c: &NoPenetrationConstants, inp: &NoPenetrationInput, a: usize) -> ([f32; 3], u8) {
    let (g, p) = (inp.grid, inp.particles);
    let pa = g.posc.get(a);
    let va = p.vel.get(a);
    let mut sum = [0.0f32; 3];
    let mut count = [0u32; 3];
    // Only the cells that can hold a wall particle within 1.25 dp.
    g.for_each_cell_within(a, c.reach2.sqrt(), |range, fluid_end, off| {
        for b in fluid_end..range.end {
            let pb = g.posc.get(b);
            let r = [pa[0] - pb[0] + off[0], pa[1] - pb[1] + off[1], pa[2] - pb[2] + off[2]];
            let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            let obj = p.object[b] as usize;
            if r2 >= c.reach2 || !c.active[obj] {
                continue;
            }
            let pose = &inp.poses[obj];
            let ghost = pose.rotate(inp.rest.ghost.get(p.id[b] as usize).map(|v| v as f64)).map(|v| v as f32);
            let len = (ghost[0] * ghost[0] + ghost[1] * ghost[1] + ghost[2] * ghost[2]).sqrt();
            if !(len > 0.0 && len < c.first_layer) {
                continue;
            }
            let nrm = ghost.map(|v| v / len);
            if nrm[0] * r[0] + nrm[1] * r[1] + nrm[2] * r[2] >= 0.75 * len {
                continue;
            }
            let w = pose.velocity_at(p.pos.get(b));
            for k in 0..3 {
                let dv = va[k] - w[k] as f32;
                if nrm[k].abs() > 1e-6 && dv * nrm[k] < 0.0 {
                    count[k] += 1;
                    sum[k] -= 2.0 * dv * nrm[k] * nrm[k];
                }
            }
        }
    });
    let mut bits = 0u8;
    let mut dv = [0.0f32; 3];
    for k in 0..3 {
        if count[k] > 0 {
            bits |= 1 << k;
            dv[k] = sum[k] / count[k] as f32;
        }
    }
    (dv, bits)
}
