//! Symplectic position-Verlet predictor–corrector (Leimkuhler 1996; Domínguez et al. 2022,
//! eqs. 17–19; PHYSICS.md, "Time integration"):
//!
//! predictor, from state n over dt/2: x^{n+½} = x^n + dt/2·v^n, v^{n+½} = v^n + dt/2·a^n,
//! ρ^{n+½} = ρ^n + dt/2·ρ̇^n;
//! corrector, with the rates at n+½: v^{n+1} = v^n + dt·a^{n+½},
//! x^{n+1} = x^n + dt·(v^n + v^{n+1})/2, ρ^{n+1} = ρ^n (2 − ε)/(2 + ε), ε = −(ρ̇^{n+½}/ρ^{n+½})·dt.
//!
//! Only fluid particles move; DBC boundary particles update their density the same way, clamped
//! to ρ0 from below (`boundary/dbc.rs`).

use super::{is_fluid, update_density, UpdateConstants};
use crate::boundary::no_penetration::NoPenetration;
use crate::interaction::Rates;
use crate::particles::{ParticleKind, Particles};
use crate::reorder::{PermuteScratch, Reorder};
use crate::soa::Soa3;
use crate::watchdog::Limits;
use rayon::prelude::*;

/// State at the start of the step (n), kept for the corrector.
#[derive(Clone, Debug, Default)]
pub struct SymplecticState {
    pub pos_pre: Soa3<f64>,
    pub vel_pre: Soa3<f32>,
    pub rho_pre: Vec<f32>,
}

impl SymplecticState {
    pub(crate) fn permute(&mut self, r: &Reorder, s: &mut PermuteScratch) {
        r.apply_soa3(&mut self.pos_pre, &mut s.f64s);
        r.apply_soa3(&mut self.vel_pre, &mut s.f32s);
        r.apply(&mut self.rho_pre, &mut s.f32s);
    }
}

const MIN_LEN: usize = 4096;

/// Particles per task of [`update_each`].
const TASK: usize = 4096;

/// The predictor over dt/2 from the rates at n. Writes the watchdog flags into `flags`.
#[allow(clippy::too_many_arguments)]
pub fn predictor(c: &UpdateConstants, lim: &Limits, p: &mut Particles, r: &Rates, st: &mut SymplecticState, dt: f64, codes: &[f32], flags: &mut [u8]) {
    st.pos_pre.copy_from(&p.pos);
    st.vel_pre.copy_from(&p.vel);
    st.rho_pre.clear();
    st.rho_pre.extend_from_slice(&p.rho);
    let half = 0.5 * dt;
    let hf = half as f32;
    let (g, ace) = (c.gravity, [&r.ace.x, &r.ace.y, &r.ace.z]);
    update_each(lim, p, &st.pos_pre, codes, flags, |i, kind, x, v, rho| {
        if is_fluid(kind) {
            for a in 0..3 {
                x[a] += half * v[a] as f64;
                v[a] += hf * (ace[a][i] + g[a]);
            }
        }
        let new = *rho + hf * r.arc[i];
        *rho = update_density(kind, codes[i], *rho, new, c.rho0);
    });
}

/// The corrector over dt from the rates at n+½. Along the axes `nopen` corrects (the mDBC v2
/// penetration control, `boundary/no_penetration.rs`): v^{n+1} = v^n + Δv, x^{n+1} = x^n + dt·v^{n+1}.
#[allow(clippy::too_many_arguments)]
pub fn corrector(
    c: &UpdateConstants,
    lim: &Limits,
    p: &mut Particles,
    r: &Rates,
    st: &SymplecticState,
    dt: f64,
    codes: &[f32],
    nopen: Option<&NoPenetration>,
    flags: &mut [u8],
) {
    let dtf = dt as f32;
    let (g, ace) = (c.gravity, [&r.ace.x, &r.ace.y, &r.ace.z]);
    let (x0, v0) = (&st.pos_pre, &st.vel_pre);
    let shift = nopen.map(|np| (&np.axes, [&np.dv.x, &np.dv.y, &np.dv.z]));
    update_each(lim, p, x0, codes, flags, |i, kind, x, v, rho| {
        let eps = -(r.arc[i] / *rho) * dtf;
        let new = st.rho_pre[i] * (2.0 - eps) / (2.0 + eps);
        *rho = update_density(kind, codes[i], *rho, new, c.rho0);
        if is_fluid(kind) {
            let (x0i, v0i) = (x0.get(i), v0.get(i));
            for a in 0..3 {
                match shift {
                    Some((axes, dv)) if axes[i] & (1 << a) != 0 => {
                        let vn = v0i[a] + dv[a][i];
                        x[a] = x0i[a] + dt * vn as f64;
                        v[a] = vn;
                    }
                    _ => {
                        let vn = v0i[a] + dtf * (ace[a][i] + g[a]);
                        x[a] = x0i[a] + dt * 0.5 * (v0i[a] as f64 + vn as f64);
                        v[a] = vn;
                    }
                }
            }
        }
    });
}

/// One parallel loop over the particles (tasks of [`TASK`]): `f(i, kind, x, v, ρ)` updates
/// particle i's position (m), velocity (m/s) and density (kg/m³) in place, then its watchdog flag
/// is set (displacement measured from `x0`). One loop for every field, instead of one per field.
fn update_each(
    lim: &Limits,
    p: &mut Particles,
    x0: &Soa3<f64>,
    codes: &[f32],
    flags: &mut [u8],
    f: impl Fn(usize, ParticleKind, &mut [f64; 3], &mut [f32; 3], &mut f32) + Sync + Send,
) {
    // The zipped chunks stop at the shortest array: every array must hold every particle.
    assert_eq!(flags.len(), p.len(), "one watchdog flag per particle");
    let kind = &p.kind;
    let (x, y, z) = p.pos.split_mut();
    let (vx, vy, vz) = p.vel.split_mut();
    let chunks =
        (x.par_chunks_mut(TASK), y.par_chunks_mut(TASK), z.par_chunks_mut(TASK), vx.par_chunks_mut(TASK), vy.par_chunks_mut(TASK), vz.par_chunks_mut(TASK));
    (chunks, p.rho.par_chunks_mut(TASK), flags.par_chunks_mut(TASK)).into_par_iter().enumerate().for_each(|(t, ((x, y, z, vx, vy, vz), rho, flag))| {
        for j in 0..x.len() {
            let i = t * TASK + j;
            let (mut xi, mut vi) = ([x[j], y[j], z[j]], [vx[j], vy[j], vz[j]]);
            f(i, kind[i], &mut xi, &mut vi, &mut rho[j]);
            [x[j], y[j], z[j]] = xi;
            [vx[j], vy[j], vz[j]] = vi;
            flag[j] = flag_of(lim, kind[i], xi, vi, rho[j], x0.get(i), codes[i]);
        }
    });
}

/// Watchdog flags of every particle after an update (displacement measured from `pos_ref`).
pub(crate) fn check(lim: &Limits, p: &Particles, pos_ref: &Soa3<f64>, codes: &[f32], flags: &mut [u8]) {
    flags.par_iter_mut().enumerate().with_min_len(MIN_LEN).for_each(|(i, f)| {
        *f = flag_of(lim, p.kind[i], p.pos.get(i), p.vel.get(i), p.rho[i], pos_ref.get(i), codes[i]);
    });
}

/// One particle's watchdog flag after an update (displacement measured from `x0`).
#[inline(always)]
fn flag_of(lim: &Limits, kind: ParticleKind, x: [f64; 3], v: [f32; 3], rho: f32, x0: [f64; 3], code: f32) -> u8 {
    match kind {
        ParticleKind::Fluid => {
            let d2 = (x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2) + (x[2] - x0[2]).powi(2);
            lim.check_fluid(x, v, rho, d2)
        }
        ParticleKind::Boundary | ParticleKind::Floating => lim.check_boundary(rho, code),
    }
}
