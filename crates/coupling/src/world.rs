//! The rapier world of a scene: floating bodies as dynamic rigid bodies, walls and obstacles as
//! fixed colliders built from the same boxes as their particles, moving walls as kinematic
//! bodies following their prescribed motion. Rapier detects the contacts (its narrow phase) and
//! integrates the bodies; the contact forces are the Hertzian law of `contact.rs`, applied as
//! external forces (rapier's own impulse solver is switched off for every pair through the
//! contact-pair hook), on substeps short enough to resolve each contact. Gravity is rapier's:
//! the fluid loads from SPH exclude it.
//!
//! Coupling with the symplectic SPH step: the predictor advances the bodies over dt/2 under the
//! fluid load at t; the corrector restores the bodies to t and advances them over dt under the
//! load at t + dt/2 — the bodies' midpoint rule, as the fluid's.

use crate::contact::{self, hertz};
use crate::material::{Material, PairMaterial};
use crate::records::{BodySample, Records};
use crate::shape::{MassProps, Shape};
use rapier3d_f64::prelude::*;
use sph_core::bodies::{BodyDynamics, BodyLoad, Stage};
use sph_core::boundary::motion::{Motion, Pose as SphPose};
use std::any::Any;
use std::time::Instant;

type V = rapier3d_f64::math::Vector;
type Q = rapier3d_f64::math::Rotation;
type RPose = rapier3d_f64::math::Pose;

/// Version of the bytes of [`BodyDynamics::save_state`].
const STATE_FORMAT: u32 = 1;

/// What a checkpoint keeps of the bodies (CBOR): the whole rapier world — poses, velocities,
/// the broad phase and the narrow phase's contact manifolds, which the next substep's Hertz
/// forces are computed from — and the records. Rebuilding the world from the poses alone
/// would start without manifolds and visit the contact pairs in another order: not the same bits.
#[derive(serde::Serialize)]
struct SavedRef<'a> {
    format: u32,
    bodies: usize,
    world: &'a PhysicsWorld,
    records: &'a Records,
    time_spent: f64,
    substeps: u64,
}

#[derive(serde::Deserialize)]
struct Saved {
    format: u32,
    bodies: usize,
    world: PhysicsWorld,
    records: Records,
    time_spent: f64,
    substeps: u64,
}

/// A floating body as the case states it.
#[derive(Clone, Debug)]
pub struct BodySpec {
    /// Its index among the simulation's objects.
    pub object: u16,
    pub name: String,
    pub shape: Shape,
    /// Position of the shape's centre at t = 0, m.
    pub centre: [f64; 3],
    /// Orientation at t = 0 (body → world), as a unit quaternion [w, x, y, z].
    pub orientation: [f64; 4],
    pub mass: MassProps,
    /// Index into the materials.
    pub material: usize,
    /// Effective radius of curvature of its contacts (Hertz), m.
    pub contact_radius: f64,
    /// Initial velocity of the centre of mass, m/s, and angular velocity, rad/s.
    pub velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
    /// In a 2D case: the body's width across the plane (m). The SPH loads (per metre of width)
    /// are multiplied by it, and the body moves in the x–z plane only.
    pub planar_width: Option<f64>,
}

/// A wall or obstacle as rapier sees it: boxes (centre, half extents, m), fixed or moving.
#[derive(Clone, Debug)]
pub struct SolidSpec {
    pub object: u16,
    pub name: String,
    pub boxes: Vec<([f64; 3], [f64; 3])>,
    pub material: usize,
    pub motion: Option<Motion>,
}

/// Everything the world is built from.
#[derive(Clone, Debug)]
pub struct WorldSpec {
    /// m/s².
    pub gravity: [f64; 3],
    pub materials: Vec<Material>,
    pub bodies: Vec<BodySpec>,
    pub solids: Vec<SolidSpec>,
    /// Names of all the simulation's objects (for the records).
    pub object_names: Vec<String>,
    /// Time between body samples, s.
    pub sample_interval: f64,
    /// The largest number of substeps one stage may take before the run stops.
    pub max_substeps: usize,
}

/// What a collider belongs to.
#[derive(Clone, Copy, Debug)]
struct Owner {
    object: u16,
    material: usize,
    /// Index among the bodies, for a floating body's collider.
    body: Option<usize>,
    /// Index among the moving solids, for a kinematic collider.
    moving: Option<usize>,
}

impl Owner {
    fn encode(self) -> u128 {
        let b = self.body.map_or(0, |b| b as u128 + 1);
        let m = self.moving.map_or(0, |m| m as u128 + 1);
        self.object as u128 | (self.material as u128) << 16 | b << 32 | m << 64
    }

    fn decode(v: u128) -> Owner {
        let b = (v >> 32) as u32;
        let m = (v >> 64) as u32;
        Owner { object: v as u16, material: (v >> 16) as u16 as usize, body: (b > 0).then(|| b as usize - 1), moving: (m > 0).then(|| m as usize - 1) }
    }
}

struct Body {
    handle: RigidBodyHandle,
    object: u16,
    mass: f64,
    /// Centre of mass in the body frame, m.
    /// Centre of mass and orientation at t = 0.
    c0: V,
    q0_inv: Q,
    contact_radius: f64,
    /// Factor from the SPH loads to newtons (the width of a 2D body; 1 in 3D).
    load_scale: f64,
}

struct Moving {
    handle: RigidBodyHandle,
    motion: Motion,
}

/// Switches rapier's impulse solver off: contacts are computed (manifolds), and our Hertzian
/// law applies the forces.
struct NoImpulses;

impl PhysicsHooks for NoImpulses {
    fn filter_contact_pair(&self, ctx: &PairFilterContext) -> Option<SolverFlags> {
        let dynamic = |h: Option<RigidBodyHandle>| h.is_some_and(|h| ctx.bodies[h].is_dynamic());
        (dynamic(ctx.rigid_body1) || dynamic(ctx.rigid_body2)).then_some(SolverFlags::empty())
    }
}

/// The floating bodies of a simulation, in rapier.
pub struct RigidBodies {
    world: PhysicsWorld,
    bodies: Vec<Body>,
    objects: Vec<u16>,
    moving: Vec<Moving>,
    pairs: Vec<Vec<PairMaterial>>,
    saved: Vec<(RPose, V, V)>,
    saved_moving: Vec<RPose>,
    records: Records,
    max_substeps: usize,
    /// Wall time spent in `advance`, s.
    pub time_spent: f64,
    /// Substeps taken, all stages.
    pub substeps: u64,
}

fn v3(a: [f64; 3]) -> V {
    V::new(a[0], a[1], a[2])
}

fn arr(v: V) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl RigidBodies {
    pub fn new(spec: WorldSpec) -> Result<Self, String> {
        let mut world = PhysicsWorld { gravity: v3(spec.gravity), ..Default::default() };
        let ip = &mut world.integration_parameters;
        ip.normalized_max_linear_velocity = 1.0e6;
        ip.contact_recycling = false;
        // One solver substep: rapier's step is then exactly v += a·h, x += v·h (the drift of our
        // kick–drift–kick); there are no rapier constraints to iterate on.
        ip.num_solver_iterations = 1;
        let pairs = spec.materials.iter().map(|a| spec.materials.iter().map(|b| PairMaterial::new(a, b)).collect()).collect();
        let mut moving = Vec::new();
        for s in &spec.solids {
            let (rb, mv) = match &s.motion {
                None => (RigidBodyBuilder::fixed(), None),
                Some(m) => (RigidBodyBuilder::kinematic_position_based(), Some(m.clone())),
            };
            let handle = world.insert_body(rb);
            let owner = Owner { object: s.object, material: s.material, body: None, moving: mv.as_ref().map(|_| moving.len()) };
            for (c, h) in &s.boxes {
                let col =
                    ColliderBuilder::cuboid(h[0], h[1], h[2]).translation(v3(*c)).user_data(owner.encode()).active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
                world.insert_collider(col, Some(handle));
            }
            if let Some(motion) = mv {
                moving.push(Moving { handle, motion });
            }
        }
        let mut bodies = Vec::new();
        for (k, b) in spec.bodies.iter().enumerate() {
            let q0 = Q::from_xyzw(b.orientation[1], b.orientation[2], b.orientation[3], b.orientation[0]).normalize();
            let mp = MassProperties::new(v3(b.mass.com), b.mass.mass, v3(b.mass.inertia));
            let rb = RigidBodyBuilder::dynamic()
                .pose(RPose::from_parts(v3(b.centre), q0))
                .additional_mass_properties(mp)
                .linvel(v3(b.velocity))
                .angvel(v3(b.angular_velocity))
                .can_sleep(false);
            let rb = if b.planar_width.is_some() {
                rb.locked_axes(LockedAxes::TRANSLATION_LOCKED_Y | LockedAxes::ROTATION_LOCKED_X | LockedAxes::ROTATION_LOCKED_Z)
            } else {
                rb
            };
            let handle = world.insert_body(rb);
            let owner = Owner { object: b.object, material: b.material, body: Some(k), moving: None };
            let col = b.shape.collider().user_data(owner.encode()).active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
            world.insert_collider(col, Some(handle));
            let com_local = v3(b.mass.com);
            bodies.push(Body {
                handle,
                object: b.object,
                mass: b.mass.mass,
                c0: v3(b.centre) + q0 * com_local,
                q0_inv: q0.inverse(),
                contact_radius: b.contact_radius,
                load_scale: b.planar_width.unwrap_or(1.0),
            });
        }
        let objects = bodies.iter().map(|b| b.object).collect();
        let records = Records::new(spec.bodies.iter().map(|b| b.name.clone()).collect(), spec.object_names.clone(), spec.sample_interval);
        Ok(RigidBodies {
            world,
            bodies,
            objects,
            moving,
            pairs,
            saved: Vec::new(),
            saved_moving: Vec::new(),
            records,
            max_substeps: spec.max_substeps,
            time_spent: 0.0,
            substeps: 0,
        })
    }

    /// Mass of body k, kg.
    pub fn mass(&self, k: usize) -> f64 {
        self.bodies[k].mass
    }

    pub fn records(&self) -> &Records {
        &self.records
    }

    /// The pose SPH places body k's particles by.
    fn sph_pose(&self, k: usize) -> SphPose {
        let b = &self.bodies[k];
        let rb = &self.world.bodies[b.handle];
        let rel = rb.position().rotation * b.q0_inv;
        let m = glam_to_matrix(rel);
        let c = rb.center_of_mass();
        SphPose {
            rotation: m,
            centre: arr(b.c0),
            offset: arr(c - b.c0),
            omega: arr(rb.angvel()),
            alpha: [0.0; 3],
            velocity: arr(rb.linvel()),
            acceleration: [0.0; 3],
        }
    }

    fn save(&mut self) {
        self.saved = self
            .bodies
            .iter()
            .map(|b| {
                let rb = &self.world.bodies[b.handle];
                (*rb.position(), rb.linvel(), rb.angvel())
            })
            .collect();
        self.saved_moving = self.moving.iter().map(|m| *self.world.bodies[m.handle].position()).collect();
    }

    fn restore(&mut self) {
        for (b, (p, v, w)) in self.bodies.iter().zip(&self.saved) {
            let rb = &mut self.world.bodies[b.handle];
            rb.set_position(*p, true);
            rb.set_linvel(*v, true);
            rb.set_angvel(*w, true);
        }
        for (m, p) in self.moving.iter().zip(&self.saved_moving) {
            self.world.bodies[m.handle].set_position(*p, true);
        }
    }

    /// Velocity of the material point of `owner` at `x`, m/s.
    fn point_velocity(&self, owner: &Owner, handle: Option<RigidBodyHandle>, x: V, t: f64) -> V {
        if owner.body.is_some() {
            return handle.map_or(V::ZERO, |h| self.world.bodies[h].velocity_at_point(x));
        }
        match owner.moving {
            Some(m) => v3(self.moving[m].motion.pose(t).velocity_at(arr(x))),
            None => V::ZERO,
        }
    }

    /// Contact forces at the current poses, from the manifolds of the last detection: per body
    /// (force, torque about its centre of mass), per body and partner object (force), and the
    /// substep the contacts allow.
    fn contact_forces(&self, t: f64, dt_sub: f64, per_pair: &mut [Vec<[f64; 3]>]) -> (Vec<(V, V)>, f64) {
        let mut out = vec![(V::ZERO, V::ZERO); self.bodies.len()];
        let mut limit = f64::INFINITY;
        for row in per_pair.iter_mut() {
            row.iter_mut().for_each(|f| *f = [0.0; 3]);
        }
        let g = self.world.gravity.length();
        for pair in self.world.narrow_phase.contact_pairs() {
            let (c1, c2) = (&self.world.colliders[pair.collider1], &self.world.colliders[pair.collider2]);
            let (o1, o2) = (Owner::decode(c1.user_data), Owner::decode(c2.user_data));
            if o1.body.is_none() && o2.body.is_none() {
                continue;
            }
            let pm = &self.pairs[o1.material][o2.material];
            let mass = |o: &Owner| o.body.map_or(f64::INFINITY, |k| self.bodies[k].mass);
            let (m1, m2) = (mass(&o1), mass(&o2));
            let m_eff = 1.0 / (1.0 / m1 + 1.0 / m2);
            let radius = match (o1.body, o2.body) {
                (Some(a), Some(b)) => 1.0 / (1.0 / self.bodies[a].contact_radius + 1.0 / self.bodies[b].contact_radius),
                (Some(a), None) => self.bodies[a].contact_radius,
                (None, Some(b)) => self.bodies[b].contact_radius,
                (None, None) => unreachable!(),
            };
            let weight = m_eff * g;
            let (p1, p2) = (*c1.position(), *c2.position());
            for man in pair.manifolds() {
                let s1 = man.subshape_pos1().copied().unwrap_or(RPose::IDENTITY);
                let s2 = man.subshape_pos2().copied().unwrap_or(RPose::IDENTITY);
                let n = (p1 * s1).rotation * man.local_n1;
                for pt in &man.points {
                    let x1 = (p1 * s1).transform_point(pt.local_p1);
                    let x2 = (p2 * s2).transform_point(pt.local_p2);
                    let delta = -(x2 - x1).dot(n);
                    let xc = 0.5 * (x1 + x2);
                    let vrel = self.point_velocity(&o2, c2.parent(), xc, t) - self.point_velocity(&o1, c1.parent(), xc, t);
                    let vn = vrel.dot(n);
                    let resolve = contact::substep_limit(pm, radius, m_eff, delta.max(0.0), vn, weight);
                    // A gap: no limit while it opens; while it closes, up to half the time to touch.
                    limit = limit.min(match (delta > 0.0, vn < 0.0) {
                        (true, _) => resolve,
                        (false, true) => resolve.max(0.5 * -delta / -vn),
                        (false, false) => f64::INFINITY,
                    });
                    if delta <= 0.0 {
                        continue;
                    }
                    let vt = vrel - n * vn;
                    let f = hertz(pm, radius, m_eff, delta, vn, arr(vt), dt_sub);
                    let f2 = n * f.normal + v3(f.tangential);
                    for (owner, sign) in [(&o2, 1.0), (&o1, -1.0)] {
                        if let Some(k) = owner.body {
                            let b = &self.bodies[k];
                            let com = self.world.bodies[b.handle].center_of_mass();
                            out[k].0 += f2 * sign;
                            out[k].1 += (xc - com).cross(f2 * sign);
                            let other = if sign > 0.0 { o1.object } else { o2.object } as usize;
                            let slot = &mut per_pair[k][other];
                            for d in 0..3 {
                                slot[d] += sign * arr(f2)[d];
                            }
                        }
                    }
                }
            }
        }
        (out, limit)
    }
}

fn glam_to_matrix(q: Q) -> [[f64; 3]; 3] {
    let m = rapier3d_f64::math::Matrix::from_quat(q);
    // glam matrices are column-major: row i, column j is col(j)[i].
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m.col(j)[i]))
}

impl BodyDynamics for RigidBodies {
    fn bodies(&self) -> &[u16] {
        &self.objects
    }

    fn initial_centres(&self) -> Vec<[f64; 3]> {
        self.bodies.iter().map(|b| arr(b.c0)).collect()
    }

    fn advance(&mut self, stage: Stage, t: f64, dt: f64, loads: &[BodyLoad], poses: &mut [SphPose]) -> Result<(), String> {
        let start = Instant::now();
        let loads: Vec<BodyLoad> = loads
            .iter()
            .zip(&self.bodies)
            .map(|(l, b)| BodyLoad { force: l.force.map(|v| v * b.load_scale), torque: l.torque.map(|v| v * b.load_scale) })
            .collect();
        match stage {
            Stage::Predictor => self.save(),
            Stage::Corrector => self.restore(),
            Stage::Full => {}
        }
        let record = stage != Stage::Predictor;
        let n_obj = self.records.object_count();
        let mut per_pair = vec![vec![[0.0; 3]; n_obj]; self.bodies.len()];
        let mut elapsed = 0.0;
        let mut count = 0usize;
        // Kick–drift–kick (velocity Verlet) with rapier as the drift: rapier's own step is
        // symplectic Euler, first order once the substep varies through a contact (a Hertz
        // rebound then gains or loses several per cent of its speed). Rapier steps under half
        // the acceleration at the start (gravity included), and the other half, from the
        // contacts at the new poses, is applied as an impulse after it.
        let gravity = self.world.gravity;
        let (_, mut limit) = self.contact_forces(t, 0.0, &mut per_pair);
        while elapsed < dt * (1.0 - 1e-12) {
            let h = (dt - elapsed).min(limit);
            let (forces, _) = self.contact_forces(t + elapsed, h, &mut per_pair);
            for (k, b) in self.bodies.iter().enumerate() {
                let rb = &mut self.world.bodies[b.handle];
                rb.reset_forces(true);
                rb.reset_torques(true);
                rb.add_force(0.5 * (v3(loads[k].force) + forces[k].0) - 0.5 * b.mass * gravity, true);
                rb.add_torque(0.5 * (v3(loads[k].torque) + forces[k].1), true);
            }
            for m in &self.moving {
                let p = m.motion.pose(t + elapsed + h);
                let q = Q::from_mat3(&rapier3d_f64::math::Matrix::from_cols(
                    V::new(p.rotation[0][0], p.rotation[1][0], p.rotation[2][0]),
                    V::new(p.rotation[0][1], p.rotation[1][1], p.rotation[2][1]),
                    V::new(p.rotation[0][2], p.rotation[1][2], p.rotation[2][2]),
                ));
                let c = v3(p.centre);
                let tr = c - q * c + v3(p.offset);
                self.world.bodies[m.handle].set_next_kinematic_position(RPose::from_parts(tr, q));
            }
            if record {
                for (k, b) in self.bodies.iter().enumerate() {
                    let acc = (v3(loads[k].force) + forces[k].0) / b.mass + gravity;
                    self.records.observe(k, t + elapsed, arr(acc), &per_pair[k]);
                }
            }
            self.world.integration_parameters.dt = h;
            self.world.step_with_events(&NoImpulses, &());
            let (after, next_limit) = self.contact_forces(t + elapsed + h, h, &mut per_pair);
            for (k, b) in self.bodies.iter().enumerate() {
                let rb = &mut self.world.bodies[b.handle];
                rb.apply_impulse(0.5 * h * (v3(loads[k].force) + after[k].0 + b.mass * gravity), true);
                rb.apply_torque_impulse(0.5 * h * (v3(loads[k].torque) + after[k].1), true);
            }
            limit = next_limit;
            elapsed += h;
            count += 1;
            if count > self.max_substeps {
                return Err(format!(
                    "the contacts need more than {} substeps in one stage of {dt:.3e} s at t = {t:.6} s (substep {h:.3e} s): \
                     a contact too stiff for the bodies' masses, or bodies interpenetrating",
                    self.max_substeps
                ));
            }
            if record {
                for k in 0..self.bodies.len() {
                    if self.records.due(k, t + elapsed) {
                        let pose = self.sph_pose(k);
                        let rb = &self.world.bodies[self.bodies[k].handle];
                        let q = rb.position().rotation;
                        let sample = BodySample {
                            time: t + elapsed,
                            position: arr(rb.center_of_mass()),
                            quaternion: [q.w, q.x, q.y, q.z],
                            velocity: pose.velocity,
                            angular_velocity: pose.omega,
                            acceleration: self.records.last_acceleration(k),
                            fluid_force: loads[k].force,
                            fluid_torque: loads[k].torque,
                            contact: per_pair[k].clone(),
                        };
                        self.records.push(k, sample);
                    }
                }
            }
        }
        self.substeps += count as u64;
        for (k, b) in self.bodies.iter().enumerate() {
            let pose = self.sph_pose(k);
            if !pose.offset.iter().chain(pose.velocity.iter()).all(|v| v.is_finite()) {
                return Err(format!("body '{}' reached a non-finite state at t = {:.6} s", self.records.body_name(k), t + dt));
            }
            poses[b.object as usize] = pose;
        }
        self.time_spent += start.elapsed().as_secs_f64();
        Ok(())
    }

    fn save_state(&self) -> Result<Vec<u8>, String> {
        let saved = SavedRef {
            format: STATE_FORMAT,
            bodies: self.bodies.len(),
            world: &self.world,
            records: &self.records,
            time_spent: self.time_spent,
            substeps: self.substeps,
        };
        let mut out = Vec::new();
        ciborium::into_writer(&saved, &mut out).map_err(|e| e.to_string())?;
        Ok(out)
    }

    fn load_state(&mut self, state: &[u8]) -> Result<(), String> {
        let saved: Saved = ciborium::from_reader(state).map_err(|e| format!("its body state does not decode: {e}"))?;
        if saved.format != STATE_FORMAT {
            return Err(format!("its body state is of format {}, this build reads {STATE_FORMAT}", saved.format));
        }
        if saved.bodies != self.bodies.len() || saved.records.body_count() != self.bodies.len() {
            return Err(format!("its body state has {} bodies, the case {}", saved.bodies, self.bodies.len()));
        }
        let missing = self.bodies.iter().map(|b| b.handle).chain(self.moving.iter().map(|m| m.handle)).find(|&h| saved.world.bodies.get(h).is_none());
        if let Some(h) = missing {
            return Err(format!("its rapier world lacks the rigid body {h:?} of this case"));
        }
        // What serde skips (pipeline and CCD workspaces) is rebuilt empty, as after `new`.
        let mut world = saved.world;
        world.physics_pipeline = PhysicsPipeline::new();
        world.ccd_solver = CCDSolver::new();
        self.world = world;
        self.records = saved.records;
        self.time_spent = saved.time_spent;
        self.substeps = saved.substeps;
        Ok(())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
