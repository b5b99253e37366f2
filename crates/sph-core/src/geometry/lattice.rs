//! The voxel lattice every object is sampled on: cubes of edge dp whose corners lie on multiples
//! of dp from the origin (0, 0, 0); one particle at the centre of each voxel.
//!
//! A box's faces are snapped to the nearest voxel boundary, so a fluid block of size L holds
//! round(L/dp) particles along each side and its mass is exactly ρ0 × (snapped volume); a wall's
//! first particle layer sits dp/2 behind the wall surface and the fluid's first layer dp/2 in
//! front of it (the placement mDBC assumes, English et al. 2021). In 2D (x–z plane) the lattice
//! has one voxel across y, centred on y = 0.

use super::boxes::VoxelBox;
use crate::params::Dim;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Voxel edge, m.
    pub dp: f64,
    pub dim: Dim,
}

impl Lattice {
    pub fn new(dp: f64, dim: Dim) -> Self {
        Lattice { dp, dim }
    }

    /// Index of the voxel boundary nearest to coordinate `x` (m).
    pub fn snap(&self, x: f64) -> i64 {
        // Clamped to ±2⁵³ voxels, so that box arithmetic (layers added, hi − lo) cannot overflow
        // on absurd inputs (a coordinate of 1e300 m), which the particle-count check then refuses.
        const LIMIT: f64 = (1u64 << 53) as f64;
        (x / self.dp).round().clamp(-LIMIT, LIMIT) as i64
    }

    /// The voxels of the box `[min, max]` (m) after snapping its faces.
    pub fn voxel_box(&self, min: [f64; 3], max: [f64; 3]) -> VoxelBox {
        let mut b = VoxelBox { lo: min.map(|v| self.snap(v)), hi: max.map(|v| self.snap(v)) };
        if self.dim == Dim::Two {
            b.lo[1] = 0;
            b.hi[1] = 1;
        }
        b
    }

    /// Centre of voxel `i`, m.
    pub fn centre(&self, i: [i64; 3]) -> [f64; 3] {
        let c = |k: usize| (i[k] as f64 + 0.5) * self.dp;
        match self.dim {
            Dim::Three => [c(0), c(1), c(2)],
            Dim::Two => [c(0), 0.0, c(2)],
        }
    }

    /// The snapped box in metres (voxel boundaries; in 2D y spans ±dp/2).
    pub fn extent(&self, b: &VoxelBox) -> ([f64; 3], [f64; 3]) {
        let lo = b.lo.map(|v| v as f64 * self.dp);
        let hi = b.hi.map(|v| v as f64 * self.dp);
        match self.dim {
            Dim::Three => (lo, hi),
            Dim::Two => ([lo[0], -0.5 * self.dp, lo[2]], [hi[0], 0.5 * self.dp, hi[2]]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_coordinates_snap_to_a_bounded_voxel_so_box_arithmetic_cannot_overflow() {
        let lat = Lattice { dp: 0.01, dim: Dim::Three };
        assert_eq!(lat.snap(0.125), 13);
        assert_eq!(lat.snap(1e300), 1 << 53);
        assert_eq!(lat.snap(i64::MIN as f64), -(1 << 53));
        let b = lat.voxel_box([-1e300, 0.0, 0.0], [1e300, 0.1, 0.1]);
        // hi − lo and a few layers more stay far from i64's range.
        assert_eq!(b.hi[0].checked_sub(b.lo[0]).and_then(|d| d.checked_add(10)), Some((1 << 54) + 10));
    }
}
