//! A scene of boxes → particles, their rest-frame wall vectors and the object table, ready for
//! [`crate::Simulation::new`]. Boundary particles come first (ids 0..nb, the rows of the
//! [`RestFrame`]), fluid particles after. Where two solids overlap the earlier one keeps the voxel;
//! where two fluid blocks overlap, the earlier one.

use super::boxes::{container_vectors, obstacle_vectors, Face, Region, VoxelBox};
use super::lattice::Lattice;
use crate::boundary::motion::Motion;
use crate::boundary::{BoundaryCondition, RestFrame};
use crate::eos::Tait;
use crate::particles::{ParticleKind, Particles};
use crate::simulation::ObjectInfo;
use std::sync::Arc;

/// What a solid's wall vectors are measured against.
#[derive(Clone, Debug, PartialEq)]
enum Facing {
    /// A container: the fluid is inside `inner`.
    Container { inner: VoxelBox },
    /// An obstacle: the fluid is outside `outer`, across `faces`.
    Obstacle { outer: VoxelBox, faces: Vec<Face> },
}

#[derive(Clone, Debug)]
struct Solid {
    info: ObjectInfo,
    region: Region,
    facing: Facing,
}

/// A floating body: its particles already placed (world frame, with their rest-frame wall
/// vectors) and the test of whether a point lies inside it (fluid there is not generated).
#[derive(Clone)]
struct Floating {
    info: ObjectInfo,
    particles: Vec<FloatingParticle>,
    inside: Arc<dyn Fn([f64; 3]) -> bool + Send + Sync>,
}

impl std::fmt::Debug for Floating {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Floating").field("info", &self.info).field("particles", &self.particles.len()).finish()
    }
}

/// One particle of a floating body at t = 0: position (m), ghost-node vector (m) and unit
/// normal into the fluid, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloatingParticle {
    pub pos: [f64; 3],
    pub ghost: [f64; 3],
    pub normal: [f64; 3],
}

#[derive(Clone, Debug)]
struct Fluid {
    name: String,
    b: VoxelBox,
    velocity: [f32; 3],
}

/// The scene under construction.
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    lattice: Lattice,
    solids: Vec<Solid>,
    fluids: Vec<Fluid>,
    floating: Vec<Floating>,
}

/// The generated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    pub particles: Particles,
    pub rest: RestFrame,
    /// Fluid blocks first, then the solids, then the floating bodies, in the order they were added.
    pub objects: Vec<ObjectInfo>,
    /// Particles generated per object (same order).
    pub counts: Vec<usize>,
}

/// The hydrostatic start: each fluid particle at the density of its depth below the top of the
/// water column above it (Tait law); each wall particle at that of the deepest fluid block within
/// `reach` (m) of it horizontally, so that still water starts at rest.
#[derive(Clone, Copy, Debug)]
pub struct Hydrostatic {
    pub eos: Tait,
    /// |g|, m/s² (along −z).
    pub g: f64,
    /// m.
    pub reach: f64,
}

impl SceneBuilder {
    pub fn new(lattice: Lattice) -> Self {
        SceneBuilder { lattice, solids: Vec::new(), fluids: Vec::new(), floating: Vec::new() }
    }

    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// A block of water.
    pub fn fluid(&mut self, name: &str, b: VoxelBox, velocity: [f64; 3]) -> &mut Self {
        self.fluids.push(Fluid { name: name.into(), b, velocity: velocity.map(|v| v as f32) });
        self
    }

    /// A container around `inner`: `layers` layers outside the chosen faces.
    pub fn wall(&mut self, name: &str, inner: VoxelBox, faces: &[Face], layers: i64, boundary: BoundaryCondition) -> &mut Self {
        let region = Region::wall(inner, faces, layers, self.lattice.dim);
        let info = ObjectInfo::wall(name, boundary);
        self.solids.push(Solid { info, region, facing: Facing::Container { inner } });
        self
    }

    /// An obstacle: the whole box (`layers` = None), or `layers` layers inside the chosen faces;
    /// its wall vectors point out of the chosen faces.
    pub fn obstacle(&mut self, name: &str, b: VoxelBox, faces: &[Face], layers: Option<i64>, boundary: BoundaryCondition) -> &mut Self {
        let region = match layers {
            None => Region::solid(b),
            Some(n) => Region::shell(b, faces, n, self.lattice.dim),
        };
        let info = ObjectInfo::wall(name, boundary);
        self.solids.push(Solid { info, region, facing: Facing::Obstacle { outer: b, faces: faces.to_vec() } });
        self
    }

    /// Give the last solid added a prescribed motion.
    pub fn with_motion(&mut self, motion: Motion) -> &mut Self {
        if let Some(s) = self.solids.last_mut() {
            s.info.motion = Some(motion);
        }
        self
    }

    /// A floating body made of `particles` (placed by the caller from the body's shape); fluid
    /// particles whose centre satisfies `inside` are not generated.
    pub fn floating(
        &mut self,
        name: &str,
        particles: Vec<FloatingParticle>,
        inside: Arc<dyn Fn([f64; 3]) -> bool + Send + Sync>,
        boundary: BoundaryCondition,
    ) -> &mut Self {
        self.floating.push(Floating { info: ObjectInfo::floating(name, boundary), particles, inside });
        self
    }

    /// Generate the particles: boundary first, then fluid; densities ρ0, or hydrostatic.
    pub fn build(&self, rho0: f64, hydrostatic: Option<Hydrostatic>) -> Scene {
        let lat = &self.lattice;
        let dp = lat.dp;
        let fluids: Vec<VoxelBox> = self.fluids.iter().map(|f| f.b).collect();
        let mut particles = Particles::default();
        let mut rest = RestFrame::default();
        let n_f = self.fluids.len();
        let n_s = self.solids.len();
        let mut counts = vec![0; n_f + n_s + self.floating.len()];
        let density = |v: [i64; 3], z: f64, reach: i64| -> f32 {
            let Some(h) = hydrostatic else { return rho0 as f32 };
            let near = |e: &VoxelBox, a: usize| v[a] >= e.lo[a] - reach && v[a] < e.hi[a] + reach;
            let surface = fluids
                .iter()
                .filter(|e| near(e, 0) && (lat.dim == crate::Dim::Two || near(e, 1)) && e.lo[2] <= v[2] + reach)
                .map(|e| e.hi[2] as f64 * dp)
                .fold(f64::NEG_INFINITY, f64::max);
            h.eos.density(rho0 * h.g * (surface - z).max(0.0)) as f32
        };
        let reach = hydrostatic.map_or(0, |h| (h.reach / dp).ceil() as i64);
        for (j, s) in self.solids.iter().enumerate() {
            let obj = (n_f + j) as u16;
            for v in s.region.voxels() {
                if self.solids[..j].iter().any(|e| e.region.contains(v)) {
                    continue;
                }
                let x = lat.centre(v);
                let wv = match &s.facing {
                    Facing::Container { inner } => container_vectors(inner, v, dp, lat.dim),
                    Facing::Obstacle { outer, faces } => obstacle_vectors(outer, faces, v, dp, lat.dim),
                };
                particles.push(ParticleKind::Boundary, obj, x, [0.0; 3], density(v, x[2], reach));
                rest.push(x, wv.ghost, wv.normal);
                counts[n_f + j] += 1;
            }
        }
        for (j, b) in self.floating.iter().enumerate() {
            let obj = (n_f + n_s + j) as u16;
            for q in &b.particles {
                let v = q.pos.map(|c| (c / dp).floor() as i64);
                particles.push(ParticleKind::Floating, obj, q.pos, [0.0; 3], density(v, q.pos[2], reach));
                rest.push(q.pos, q.ghost, q.normal);
                counts[n_f + n_s + j] += 1;
            }
        }
        for (i, f) in self.fluids.iter().enumerate() {
            for v in f.b.voxels() {
                if fluids[..i].iter().any(|e| e.contains(v)) {
                    continue;
                }
                let x = lat.centre(v);
                if self.floating.iter().any(|b| (b.inside)(x)) {
                    continue;
                }
                particles.push(ParticleKind::Fluid, i as u16, x, f.velocity, density(v, x[2], 0));
                counts[i] += 1;
            }
        }
        let mut objects: Vec<ObjectInfo> = self.fluids.iter().map(|f| ObjectInfo::fluid(&f.name)).collect();
        objects.extend(self.solids.iter().map(|s| s.info.clone()));
        objects.extend(self.floating.iter().map(|b| b.info.clone()));
        Scene { particles, rest, objects, counts }
    }
}
