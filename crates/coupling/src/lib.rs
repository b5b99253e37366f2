//! `coupling`: floating rigid bodies two-way coupled with rapier3d (its f64 build) — the fluid
//! force and torque on each body go to rapier as external loads at every SPH stage; rapier
//! detects the contacts with walls, obstacles and other bodies and integrates the bodies; the
//! contact forces come from a Hertzian law with the materials' E, ν, e, μ (`contact.rs`,
//! `docs/coupling.md`); the body particles are placed by the exact rigid transform of rapier's
//! pose. A simulation without bodies never touches this crate.

pub mod contact;
pub mod material;
pub mod mesh_io;
pub mod records;
pub mod shape;
pub mod world;

pub use material::{Material, PairMaterial};
pub use records::{BodyPeaks, BodySample, Peak, Records};
pub use shape::{Axis, Fill, MassProps, Sample, Shape};
pub use world::{BodySpec, RigidBodies, SolidSpec, WorldSpec};
