//! Verlet time integration (Verlet 1967; Domínguez et al. 2022, eqs. 11–13; PHYSICS.md, "Time
//! integration"): x^{n+1} = x^n + dt·v^n + ½dt²·a^n, v^{n+1} = v^{n−1} + 2dt·a^n,
//! ρ^{n+1} = ρ^{n−1} + 2dt·ρ̇^n, with an Euler step (v^{n+1} = v^n + dt·a^n,
//! ρ^{n+1} = ρ^n + dt·ρ̇^n) every `euler_every` steps to decouple the odd and even solutions.
//! One interaction per step: the cheaper, less accurate alternative to the symplectic scheme.

use super::{is_fluid, symplectic, update_density, UpdateConstants};
use crate::interaction::Rates;
use crate::particles::Particles;
use crate::reorder::{PermuteScratch, Reorder};
use crate::soa::Soa3;
use crate::watchdog::Limits;
use rayon::prelude::*;

/// The state at n−1 and the step counter.
#[derive(Clone, Debug, Default)]
pub struct VerletState {
    pub vel_m1: Soa3<f32>,
    pub rho_m1: Vec<f32>,
    /// Steps since the last Euler step.
    pub since_euler: u32,
    /// Position at the start of the step (for the displacement check).
    pub pos_start: Soa3<f64>,
}

impl VerletState {
    pub fn new(p: &Particles) -> Self {
        VerletState { vel_m1: p.vel.clone(), rho_m1: p.rho.clone(), since_euler: 0, pos_start: Soa3::default() }
    }

    pub(crate) fn permute(&mut self, r: &Reorder, s: &mut PermuteScratch) {
        r.apply_soa3(&mut self.vel_m1, &mut s.f32s);
        r.apply(&mut self.rho_m1, &mut s.f32s);
    }
}

const MIN_LEN: usize = 4096;

/// One Verlet step from the rates at n.
#[allow(clippy::too_many_arguments)]
pub fn step(c: &UpdateConstants, lim: &Limits, euler_every: u32, p: &mut Particles, r: &Rates, st: &mut VerletState, dt: f64, codes: &[f32], flags: &mut [u8]) {
    st.since_euler += 1;
    let euler = st.since_euler >= euler_every;
    if euler {
        st.since_euler = 0;
    }
    st.pos_start.copy_from(&p.pos);
    let kind = &p.kind;
    let dtf = dt as f32;
    let dt_v = if euler { dtf } else { 2.0 * dtf };
    let comps = [
        (&mut p.pos.x, &mut p.vel.x, &mut st.vel_m1.x, &r.ace.x, c.gravity[0]),
        (&mut p.pos.y, &mut p.vel.y, &mut st.vel_m1.y, &r.ace.y, c.gravity[1]),
        (&mut p.pos.z, &mut p.vel.z, &mut st.vel_m1.z, &r.ace.z, c.gravity[2]),
    ];
    for (x, v, vm1, a, g) in comps {
        x.par_iter_mut().zip(v.par_iter_mut()).zip(vm1.par_iter_mut()).enumerate().with_min_len(MIN_LEN).for_each(|(i, ((x, v), vm1))| {
            if is_fluid(kind[i]) {
                let acc = a[i] + g;
                *x += dt * *v as f64 + 0.5 * dt * dt * acc as f64;
                let base = if euler { *v } else { *vm1 };
                *vm1 = *v;
                *v = base + dt_v * acc;
            }
        });
    }
    p.rho.par_iter_mut().zip(st.rho_m1.par_iter_mut()).enumerate().with_min_len(MIN_LEN).for_each(|(i, (rho, rm1))| {
        let base = if euler { *rho } else { *rm1 };
        let new = base + dt_v * r.arc[i];
        *rm1 = *rho;
        *rho = update_density(kind[i], codes[i], *rho, new, c.rho0);
    });
    symplectic::check(lim, p, &st.pos_start, codes, flags);
}
