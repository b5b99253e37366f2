//! Particle generation from geometry: the voxel lattice, box-shaped objects, their wall vectors,
//! and scenes of them.
pub mod boxes;
pub mod lattice;
pub mod scene;
pub use boxes::{container_vectors, obstacle_vectors, Face, Region, VoxelBox, WallVectors};
pub use lattice::Lattice;
pub use scene::{FloatingParticle, Hydrostatic, Scene, SceneBuilder};
