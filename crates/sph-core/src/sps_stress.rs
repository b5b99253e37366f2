//! The SPS stress pass (`terms/sps.rs`, Dalrymple & Rogers 2006): each fluid particle's velocity
//! gradient ∇v_a = Σ_b V_b (v_b − v_a) ⊗ ∇_aW_ab over the neighbours the interaction pass sees
//! (fluid, walls switched on, floating bodies; V_b = m_b/ρ_b), then τ_a/ρ_a². Other particles
//! get zero. Runs before the interaction pass of each stage when the case uses laminar + SPS.
//!
//! DualSPHysics accumulates the gradient inside its force pass and uses it in the next one (the
//! stress lags a stage); here it comes from the current stage's velocities, so a run carries no
//! SPS state from one step to the next and checkpoints need nothing more. Like the interaction
//! pass, each particle gathers its own sums in a fixed order: the result does not depend on the
//! thread count.

use crate::boundary::code;
use crate::interaction::{InteractionInput, PairConstants};
use crate::pair_buffer::{scan, Neighbours, Pad, PairPass, L};
use crate::simd::{self, SimdLevel};
use crate::terms::sps::{tau_over_rho2, SpsConstants};
use rayon::prelude::*;

/// Particles per parallel task.
const CHUNK: usize = 128;

/// τ/ρ² of every particle (sorted order) into `tau`, with the instructions of `level` (a level
/// the CPU lacks falls back to the baseline). `inp.tau` is not read.
pub fn compute_at(level: SimdLevel, c: &PairConstants, sps: &SpsConstants, inp: &InteractionInput, tau: &mut Vec<[f32; 6]>) {
    tau.resize(inp.rho.len(), [0.0; 6]);
    let level = if level > simd::level() { SimdLevel::Baseline } else { level };
    tau.par_chunks_mut(CHUNK).enumerate().with_max_len(1).for_each(|(chunk, out)| {
        let base = chunk * CHUNK;
        match level {
            // SAFETY: `level` only names instruction sets `simd::level()` detected on this CPU.
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => unsafe { chunk_avx512(c, sps, inp, base, out) },
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => unsafe { chunk_avx2(c, sps, inp, base, out) },
            _ => chunk_generic::<{ scan::SCALAR }>(c, sps, inp, base, out),
        }
    });
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
unsafe fn chunk_avx512(c: &PairConstants, sps: &SpsConstants, inp: &InteractionInput, base: usize, out: &mut [[f32; 6]]) {
    chunk_generic::<{ scan::AVX512 }>(c, sps, inp, base, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn chunk_avx2(c: &PairConstants, sps: &SpsConstants, inp: &InteractionInput, base: usize, out: &mut [[f32; 6]]) {
    chunk_generic::<{ scan::AVX2 }>(c, sps, inp, base, out)
}

#[inline(always)]
fn chunk_generic<const SCAN: u8>(c: &PairConstants, sps: &SpsConstants, inp: &InteractionInput, base: usize, out: &mut [[f32; 6]]) {
    let mut nb = Neighbours::new();
    for (k, t) in out.iter_mut().enumerate() {
        let a = base + k;
        *t = if inp.fields.wall_code[a] == code::FLUID {
            let g = velocity_gradient::<SCAN>(c, inp, a, &mut nb);
            tau_over_rho2(sps, g, inp.rho[a])
        } else {
            [0.0; 6]
        };
    }
}

/// Per-lane partial sums of the six gradient numbers (`terms/sps.rs` convention).
struct GradientPass<'a, 'b> {
    c: &'a PairConstants,
    inp: &'a InteractionInput<'b>,
    va: [f32; 3],
    g: [[f32; L]; 6],
}

impl PairPass for GradientPass<'_, '_> {
    const FLUID_ONLY: bool = false;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        let (c, inp, fl, va, m) = (self.c, self.inp, self.inp.fields, self.va, self.c.mass);
        let g = &mut self.g;
        for grp in 0..nb.groups() {
            for j in 0..L {
                let k = grp * L + j;
                // SAFETY: as in the interaction pass: k < CAP + L and every index in the buffer is
                // a particle of this stage.
                let (b, rx, ry, rz) =
                    unsafe { (*nb.idx.get_unchecked(k) as i32 as isize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k)) };
                let (inv_rb, wc, vbx, vby, vbz) = unsafe {
                    (
                        *fl.inv_rho.as_ptr().offset(b),
                        *fl.wall_code.as_ptr().offset(b),
                        *inp.vel.x.as_ptr().offset(b),
                        *inp.vel.y.as_ptr().offset(b),
                        *inp.vel.z.as_ptr().offset(b),
                    )
                };
                // Switched-off mDBC particles are invisible, as in the interaction pass.
                let on = code::visible(wc);
                let r2 = rx * rx + ry * ry + rz * rz;
                let f = on * c.kernel.grad_factor(r2.sqrt());
                // V_b (v_b − v_a) F, times r_ab's components below.
                let w = m * inv_rb * f;
                let (du, dv, dw) = ((vbx - va[0]) * w, (vby - va[1]) * w, (vbz - va[2]) * w);
                g[0][j] += du * rx;
                g[1][j] += du * ry + dv * rx;
                g[2][j] += du * rz + dw * rx;
                g[3][j] += dv * ry;
                g[4][j] += dv * rz + dw * ry;
                g[5][j] += dw * rz;
            }
        }
    }
}

/// The velocity gradient of fluid particle `a` (1/s), six numbers.
#[inline(always)]
fn velocity_gradient<const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, a: usize, nb: &mut Neighbours) -> [f32; 6] {
    let mut pass = GradientPass { c, inp, va: inp.vel.get(a), g: [[0.0; L]; 6] };
    nb.gather::<_, SCAN>(inp.grid, inp.grid.posc.get(a), inp.grid.cell[a], c.kernel.support2, 0, Pad { index: a as u32, r: 0.0 }, &mut pass);
    pass.g.map(|lanes| lanes.iter().sum())
}
