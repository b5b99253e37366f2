//! Floating rigid bodies, seen from SPH: the fluid force and torque on each body (PHYSICS.md,
//! "Floating bodies") and the interface of whatever integrates the bodies and resolves their
//! contacts (the `coupling` crate: rapier3d). A simulation without bodies has none, and runs no
//! body code at all.
//!
//! F_k = Σ_{i ∈ k} m_i a_i and T_k = Σ_{i ∈ k} (x_i − c_k) × m_i a_i, with a_i the acceleration of
//! body particle i from its fluid neighbours (pressure and viscosity: the exact reaction of the
//! fluid's), and c_k the body's centre of mass. Gravity is not in it: the body dynamics applies
//! it, once.

use crate::boundary::motion::Pose;
use crate::interaction::Rates;
use crate::particles::{ParticleKind, Particles};
use rayon::prelude::*;

/// The fluid load on one body, N and N·m (about its centre of mass), world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyLoad {
    pub force: [f64; 3],
    pub torque: [f64; 3],
}

/// Which stage of a time step the bodies are advanced over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Symplectic predictor: from the state at t over dt/2, provisionally.
    Predictor,
    /// Symplectic corrector: from the state at t (again) over the whole dt, for good.
    Corrector,
    /// A single-stage scheme (Verlet): from t over dt, for good.
    Full,
}

/// Integrates the floating bodies and resolves their contacts.
pub trait BodyDynamics: Send {
    /// The objects (indices into the simulation's objects) that are floating bodies, in the
    /// order of the loads handed to [`BodyDynamics::advance`].
    fn bodies(&self) -> &[u16];

    /// The initial centre of mass of each body (same order), m: the `centre` of its poses.
    fn initial_centres(&self) -> Vec<[f64; 3]>;

    /// Advance the bodies over `stage` from time `t` (s) by `dt` (s) under the fluid `loads`,
    /// and write each body's new pose into `poses[object]`. An error names what went wrong.
    fn advance(&mut self, stage: Stage, t: f64, dt: f64, loads: &[BodyLoad], poses: &mut [Pose]) -> Result<(), String>;

    /// Everything the dynamics needs to continue exactly where it stands (between steps), as
    /// bytes for a checkpoint: for rapier, the whole world with its contact manifolds, and the
    /// bodies' records.
    fn save_state(&self) -> Result<Vec<u8>, String>;

    /// Take back a state from [`BodyDynamics::save_state`] of dynamics built from the same case:
    /// the next steps are then those the saved dynamics would have taken. An error says why the
    /// bytes do not fit.
    fn load_state(&mut self, state: &[u8]) -> Result<(), String>;

    /// For the owner to reach its concrete type (records, statistics).
    fn as_any(&self) -> &dyn std::any::Any;
    fn as_any_mut(&mut self) -> &mut dyn std::any::Any;
}

const CHUNK: usize = 8192;

/// The fluid load on every body: `objects[k]` is body k's object, `centres[k]` its centre of
/// mass now. Summed in fixed chunks in a fixed order, so the result does not depend on threads.
pub fn loads(p: &Particles, rates: &Rates, mass: f64, objects: &[u16], centres: &[[f64; 3]], out: &mut Vec<BodyLoad>) {
    out.clear();
    out.resize(objects.len(), BodyLoad::default());
    let partial: Vec<Vec<BodyLoad>> = (0..p.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut acc = vec![BodyLoad::default(); objects.len()];
            for i in c * CHUNK..((c + 1) * CHUNK).min(p.len()) {
                if p.kind[i] != ParticleKind::Floating {
                    continue;
                }
                let Some(k) = objects.iter().position(|&o| o == p.object[i]) else { continue };
                let a = rates.ace.get(i);
                let f = [mass * a[0] as f64, mass * a[1] as f64, mass * a[2] as f64];
                let x = p.pos.get(i);
                let r = [x[0] - centres[k][0], x[1] - centres[k][1], x[2] - centres[k][2]];
                let l = &mut acc[k];
                for d in 0..3 {
                    l.force[d] += f[d];
                }
                l.torque[0] += r[1] * f[2] - r[2] * f[1];
                l.torque[1] += r[2] * f[0] - r[0] * f[2];
                l.torque[2] += r[0] * f[1] - r[1] * f[0];
            }
            acc
        })
        .collect();
    for chunk in partial {
        for (o, c) in out.iter_mut().zip(chunk) {
            for d in 0..3 {
                o.force[d] += c.force[d];
                o.torque[d] += c.torque[d];
            }
        }
    }
}
