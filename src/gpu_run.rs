//! A case run on the GPU backend (`sph_gpu::GpuSimulation`): the steps run on the GPU and the
//! particle data stay there between outputs. The gauges are read on the GPU
//! ([`GpuStepper::sample_gauges`]: kernel sums at the depth lines' samples and the probes, forces
//! on objects; 32 B per point come back) and turned into values by sph-core's gauge code. At every
//! output the particles come back once (positions, velocities, densities: 36 B per particle over
//! the bus) into a CPU [`Simulation`] built from the same case — the *mirror* — from which the run
//! loop of [`crate::run`] writes the snapshots, statistics and removed particles exactly as for
//! a CPU run: one HDF5 layout. The mirror doubles the particle memory on the host, not on the GPU.
//!
//! Floating bodies run with the mirror's body dynamics: the GPU sums each body's fluid load per
//! stage, the mirror's rapier world advances the bodies — and keeps their records, which the
//! output file is written from — and the poses go back to the GPU.
//! Checkpoints of a GPU run hold the mirror's state and the GPU's particle set as it lies in
//! memory (`GpuSimulation::state`), so that a resumed run takes the same steps bit for bit.

use crate::case::{GaugeDef, GaugeKind};
use crate::output::GaugeValues;
use crate::run::RunError;
use sph_core::bodies::BodyDynamics;
use sph_core::watchdog::{Limits, RemovalReason, RemovedParticle};
use sph_core::{ParticleKind, SimState, Simulation, Stats};
use sph_gpu::gauges::ForceSelection;
use sph_gpu::{GpuError, GpuSimulation, GpuState};
use std::collections::HashSet;

/// The GPU side of a run and what it has told the mirror so far.
pub struct GpuStepper {
    sim: GpuSimulation,
    /// Ids of the removed particles already in the mirror's log.
    logged: HashSet<u32>,
    removed_log: Vec<RemovedParticle>,
    removed_by: [u64; 3],
    dt_smallest: f64,
    dt_largest: f64,
}

impl GpuStepper {
    /// The stepper of `sim`, whose floating bodies (if any) `mirror`'s body dynamics advance.
    pub fn new(mut sim: GpuSimulation, mirror: &Simulation) -> Result<Self, RunError> {
        if let Some(d) = mirror.body_dynamics() {
            sim.attach_bodies(d).map_err(|e| gpu_error(e, 0.0, 0))?;
        }
        Ok(GpuStepper { sim, logged: HashSet::new(), removed_log: Vec::new(), removed_by: [0; 3], dt_smallest: f64::INFINITY, dt_largest: 0.0 })
    }

    /// The stepper of a run resumed from a checkpoint: `sim` given its saved state back, and
    /// what the mirror (restored from the same checkpoint) was already told.
    pub fn resumed(mut sim: GpuSimulation, mirror: &Simulation) -> Result<Self, RunError> {
        if let Some(d) = mirror.body_dynamics() {
            sim.attach_bodies(d).map_err(|e| gpu_error(e, 0.0, 0))?;
            sim.set_floating_poses(mirror.poses()).map_err(|e| gpu_error(e, 0.0, 0))?;
        }
        let st = mirror.stats();
        let removed_log = mirror.removed_log().to_vec();
        Ok(GpuStepper {
            sim,
            logged: removed_log.iter().map(|r| r.id).collect(),
            removed_log,
            removed_by: st.removed,
            dt_smallest: if st.steps > 0 { st.dt_smallest } else { f64::INFINITY },
            dt_largest: if st.steps > 0 { st.dt_largest } else { 0.0 },
        })
    }

    /// The GPU's state, for a checkpoint.
    pub fn state(&self) -> Result<GpuState, RunError> {
        self.sim.state().map_err(|e| gpu_error(e, self.sim.time(), self.sim.stats().steps))
    }

    /// One step (the floating bodies by `mirror`'s body dynamics); its dt, s.
    pub fn step(&mut self, mirror: &mut Simulation) -> Result<f64, RunError> {
        let dynamics = mirror.body_dynamics_mut().map(|d| d as &mut dyn BodyDynamics);
        let dt = self.sim.step_with(dynamics).map_err(|e| gpu_error(e, self.sim.time(), self.sim.stats().steps))?.dt;
        self.dt_smallest = self.dt_smallest.min(dt);
        self.dt_largest = self.dt_largest.max(dt);
        Ok(dt)
    }

    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    pub fn steps(&self) -> u64 {
        self.sim.stats().steps
    }

    /// Slots of the GPU's particle set (removed particles keep theirs).
    pub fn slots(&self) -> usize {
        self.sim.len()
    }

    /// Particles still in the simulation.
    pub fn particles(&self) -> usize {
        self.sim.len() - self.sim.stats().removed as usize
    }

    /// The adapter and the bytes per particle of the GPU buffers, for the run's summary.
    pub fn describe(&self) -> String {
        format!("gpu: {}, {:.0} B/particle", self.sim.context().describe(), self.sim.bytes_per_particle())
    }

    /// Sample `gauges` on the GPU's current state, as `crate::run::sample_gauges` does on a CPU
    /// state (`mirror` gives the constants), without downloading the particles.
    pub fn sample_gauges(&mut self, gauges: &[GaugeDef], mirror: &Simulation) -> Result<GaugeValues, RunError> {
        let poses = self.sim.poses();
        let mut points = Vec::new();
        let mut forces = Vec::new();
        for g in gauges {
            match &g.kind {
                GaugeKind::Depth(d) => points.extend(d.sample_heights(mirror.params().dp).into_iter().map(|z| [d.x, d.y, z])),
                GaugeKind::Point { position, attached } => points.push(attached.map_or(*position, |o| poses[o as usize].place(*position))),
                GaugeKind::Force { object, region } => forces.push(ForceSelection { object: *object, region: *region }),
            }
        }
        let r = self.sim.measure(&points, &forces).map_err(|e| gpu_error(e, self.sim.time(), self.sim.stats().steps))?;
        let p = mirror.params();
        let (mut next_point, mut next_force) = (0, 0);
        Ok(gauges
            .iter()
            .map(|g| match &g.kind {
                GaugeKind::Depth(d) => {
                    let first = next_point;
                    next_point += d.sample_heights(p.dp).len();
                    let z = d.surface_by(p.dp, p.mass, p.dim, |k, _| p.mass * r.points[first + k].vw);
                    vec![z, z - d.bottom]
                }
                GaugeKind::Point { .. } => {
                    next_point += 1;
                    match r.points[next_point - 1].values() {
                        Some(v) => vec![v.pressure, v.density, v.velocity[0], v.velocity[1], v.velocity[2]],
                        None => vec![f64::NAN; 5],
                    }
                }
                GaugeKind::Force { .. } => {
                    next_force += 1;
                    let f = r.forces[next_force - 1];
                    vec![f.pressure[0], f.pressure[1], f.pressure[2], f.viscous[0], f.viscous[1], f.viscous[2]]
                }
            })
            .collect())
    }

    /// Bring the GPU's state into `mirror`: particles, time, counters, and the particles
    /// removed since the last sync (the time of their removal is that of this sync; the reason
    /// is read from the state they were removed with).
    pub fn sync(&mut self, mirror: &mut Simulation) -> Result<(), RunError> {
        let (particles, removed) = self.sim.download().map_err(|e| gpu_error(e, self.sim.time(), self.sim.stats().steps))?;
        // The reason from the state it was removed with, by the CPU watchdog's own test: outside
        // the domain, density out of range, else the displacement limit (which needs the step).
        let limits = Limits::new(mirror.params());
        let time = self.sim.time();
        for r in removed {
            if !self.logged.insert(r.id) {
                continue;
            }
            let reason = RemovalReason::from_code(limits.check_fluid(r.pos, [0.0; 3], r.rho, 0.0)).unwrap_or(RemovalReason::Displacement);
            self.removed_by[reason as usize - 1] += 1;
            self.removed_log.push(RemovedParticle { id: r.id, object: r.object, time, pos: r.pos, rho: r.rho, reason });
        }
        let g = self.sim.stats();
        let stats = Stats {
            steps: g.steps,
            dt_clamped: g.dt_clamped,
            dt_smallest: if g.steps > 0 { self.dt_smallest } else { mirror.stats().dt_smallest },
            dt_largest: if g.steps > 0 { self.dt_largest } else { mirror.stats().dt_largest },
            particle_steps: g.particle_steps,
            removed: self.removed_by,
            initial_fluid: g.initial_fluid,
            no_penetration: g.no_penetration,
        };
        let v = self.sim.verlet_previous().map_err(|e| gpu_error(e, time, g.steps))?.unwrap_or_default();
        let (verlet_vel_m1, verlet_rho_m1, verlet_since_euler) = (v.vel_m1, v.rho_m1, v.since_euler);
        let state = SimState {
            particles,
            time,
            stats,
            removed_log: self.removed_log.clone(),
            verlet_vel_m1,
            verlet_rho_m1,
            verlet_since_euler,
            // Prescribed motions are evaluated anew at `time` by the restore; the floating
            // bodies' poses are the GPU's (the body dynamics, the mirror's own, stay as they are).
            poses: mirror
                .poses()
                .iter()
                .zip(self.sim.floating_poses())
                .zip(mirror.objects())
                .map(|((&p, &f), o)| if o.kind == ParticleKind::Floating { f } else { p })
                .collect(),
            bodies: None,
        };
        mirror.restore(state)?;
        Ok(())
    }
}

/// A GPU error as a run error, with when it happened.
fn gpu_error(error: GpuError, time: f64, steps: u64) -> RunError {
    RunError::Gpu { error, time, steps }
}
