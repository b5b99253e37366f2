//! The cell grid and its neighbour iteration against brute force, on random sets with particles on
//! cell borders, in 2D and 3D.

use sph_core::neighbours::CellGrid;
use sph_core::soa::Soa3;
use sph_core::{Dim, ParticleKind};
use std::collections::BTreeSet;

/// A small deterministic generator (xorshift), so the test needs no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A grid of cells of `cs` (m) over `pos`, sorted and finished as the solver does it, with the
/// positions and kinds in the sorted order.
fn sorted_grid(
    dim: Dim,
    min: [f64; 3],
    max: [f64; 3],
    cs: f64,
    support: f64,
    pos: &Soa3<f64>,
    kinds: &[ParticleKind],
) -> (CellGrid, Soa3<f64>, Vec<ParticleKind>) {
    let mut grid = CellGrid::new(dim, min, max, cs, support);
    let (perm, kept) = grid.sort(pos, kinds, &vec![0u8; pos.len()]);
    assert_eq!(kept, pos.len());
    let perm: Vec<u32> = perm.to_vec();
    let mut sorted = Soa3::default();
    let mut sorted_kind = Vec::new();
    for &i in &perm {
        sorted.push(pos.get(i as usize));
        sorted_kind.push(kinds[i as usize]);
    }
    grid.finish(&mut Vec::new());
    (grid, sorted, sorted_kind)
}

/// `cells_per_support`: 1 for cells of 2h, 2 for cells of h (the solver's).
fn check(dim: Dim, seed: u64, x0: f64, cells_per_support: f64) {
    let h = 0.013;
    let cs = 2.0 * h / cells_per_support;
    let min = [x0 - 0.1, -0.05, 0.0];
    let max = [x0 + 0.2, 0.15, 0.17];
    let mut rng = Rng(seed);
    let mut pos = Soa3::default();
    for i in 0..3000 {
        let mut p = [0.0; 3];
        for a in 0..3 {
            p[a] = min[a] + rng.next() * (max[a] - min[a]);
        }
        // Every third particle exactly on a cell border along some axis, some on the domain edge.
        if i % 3 == 0 {
            let a = i % 2 * 2;
            let k = (rng.next() * ((max[a] - min[a]) / cs)).floor();
            p[a] = min[a] + k * cs;
        }
        if i % 97 == 0 {
            p[0] = max[0];
        }
        if dim == Dim::Two {
            p[1] = 0.0;
        }
        pos.push(p);
    }
    let kinds: Vec<ParticleKind> = (0..pos.len()).map(|i| if i % 5 == 0 { ParticleKind::Boundary } else { ParticleKind::Fluid }).collect();
    let (grid, sorted, sorted_kind) = sorted_grid(dim, min, max, cs, 2.0 * h, &pos, &kinds);
    let n = sorted.len();
    let support2 = (2.0 * h) * (2.0 * h);
    let mut checked = 0;
    for a in (0..n).step_by(7) {
        let mut found = BTreeSet::new();
        let pa = grid.posc.get(a);
        grid.for_each_neighbour_cell(grid.cell[a], |range, fluid_end, off| {
            for b in range.clone() {
                // Within a cell: fluid first, then boundary.
                assert_eq!(sorted_kind[b] == ParticleKind::Fluid, b < fluid_end);
                let r = [pa[0] + off[0] - grid.posc.x[b], pa[1] + off[1] - grid.posc.y[b], pa[2] + off[2] - grid.posc.z[b]];
                let r2 = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) as f64;
                // The f32 cell-relative distance equals the f64 one to 10 nm anywhere in the domain.
                let x = sorted.get(a);
                let y = sorted.get(b);
                let exact = (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2);
                assert!((r2.sqrt() - exact.sqrt()).abs() < 1e-8, "pair distance² {r2} vs {exact}");
                if exact < support2 {
                    found.insert(b);
                }
            }
        });
        let brute: BTreeSet<usize> = (0..n)
            .filter(|&b| {
                let x = sorted.get(a);
                let y = sorted.get(b);
                (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2) < support2
            })
            .collect();
        assert_eq!(found, brute, "{dim:?}: neighbours of particle {a} at {:?}", sorted.get(a));
        checked += brute.len();
        // The cells within a radius below and above one cell hold every particle within it.
        for radius in [0.4 * h as f32, 1.3 * h as f32] {
            let r2max = (radius as f64).powi(2);
            let mut near = BTreeSet::new();
            grid.for_each_cell_within(a, radius, |range, _, _| {
                for b in range {
                    let (x, y) = (sorted.get(a), sorted.get(b));
                    if (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2) < r2max {
                        near.insert(b);
                    }
                }
            });
            let within: BTreeSet<usize> = brute
                .iter()
                .copied()
                .filter(|&b| {
                    let (x, y) = (sorted.get(a), sorted.get(b));
                    (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2) < r2max
                })
                .collect();
            assert_eq!(near, within, "{dim:?}: particles within {radius} m of particle {a}");
        }
    }
    assert!(checked > 1000, "the test must exercise many pairs, got {checked}");
    // Cells are contiguous and in order.
    for i in 1..n {
        assert!(grid.cell[i - 1] <= grid.cell[i]);
    }
}

#[test]
fn grid_finds_exactly_the_brute_force_neighbours_3d() {
    check(Dim::Three, 0x9e3779b97f4a7c15, 0.0, 1.0);
    check(Dim::Three, 0x9e3779b97f4a7c15, 0.0, 2.0);
}

#[test]
fn grid_finds_exactly_the_brute_force_neighbours_2d() {
    check(Dim::Two, 0x2545f4914f6cdd1d, 0.0, 1.0);
    check(Dim::Two, 0x2545f4914f6cdd1d, 0.0, 2.0);
}

/// At the far end of a 30 m flume the cell-relative f32 distances keep their 10 nm precision
/// (global f32 coordinates would be quantised to 1.9 µm there).
#[test]
fn pair_distances_stay_precise_30_m_from_the_origin() {
    check(Dim::Three, 0x51f15e5ba5e0b3c1, 30.0, 2.0);
}

#[test]
fn sort_sends_flagged_particles_to_the_removal_bin() {
    let mut pos = Soa3::default();
    for i in 0..100 {
        pos.push([i as f64 * 0.01, 0.0, 0.0]);
    }
    let mut flags = vec![0u8; 100];
    flags[3] = 1;
    flags[50] = 2;
    let kinds = vec![ParticleKind::Fluid; 100];
    let mut grid = CellGrid::new(Dim::Two, [0.0; 3], [1.0, 0.0, 1.0], 0.05, 0.05);
    let (perm, kept) = grid.sort(&pos, &kinds, &flags);
    assert_eq!(kept, 98);
    assert_eq!(&perm[98..], &[3, 50]);
    assert_eq!(grid.removal_range(), 98..100);
}

/// `CellGrid::fluid_near` against brute force: fluid only in one corner of a box of boundary
/// particles, so that most cells see no fluid; a particle of a cell marked 0 has no fluid
/// particle within 2h, and a cell is marked 1 exactly when a cell within `reach` holds fluid.
fn check_fluid_near(dim: Dim, cells_per_support: f64) {
    let h = 0.013;
    let (support, cs) = (2.0 * h, 2.0 * h / cells_per_support);
    let (min, max) = ([0.0, 0.0, 0.0], [0.4, 0.3, 0.3]);
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let (mut pos, mut kinds) = (Soa3::default(), Vec::new());
    for i in 0..4000 {
        let mut p = [0.0; 3];
        for a in 0..3 {
            p[a] = min[a] + rng.next() * (max[a] - min[a]);
        }
        if dim == Dim::Two {
            p[1] = 0.0;
        }
        let fluid = p[0] < 0.1 && p[2] < 0.1 && i % 2 == 0;
        pos.push(p);
        kinds.push(if fluid { ParticleKind::Fluid } else { ParticleKind::Boundary });
    }
    let (grid, sorted, sorted_kind) = sorted_grid(dim, min, max, cs, support, &pos, &kinds);
    let mut marks = [0usize; 2];
    for c in 0..grid.cell_count() {
        let mut any = false;
        grid.for_each_neighbour_cell(c as u32, |r, fluid_end, _| any |= fluid_end > r.start);
        assert_eq!(grid.fluid_near[c] != 0, any, "cell {c}");
        marks[any as usize] += 1;
    }
    assert!(marks[0] > marks[1] && marks[1] > 0, "cells without / with fluid near: {marks:?}");
    let mut isolated = 0;
    for a in 0..sorted.len() {
        if !grid.fluid_in_reach(a) {
            isolated += 1;
            let x = sorted.get(a);
            for b in (0..sorted.len()).filter(|&b| sorted_kind[b] == ParticleKind::Fluid) {
                let y = sorted.get(b);
                let d2: f64 = (0..3).map(|k| (x[k] - y[k]).powi(2)).sum();
                assert!(d2 >= support * support, "particle {a} in a cell marked without fluid has fluid {b} within 2h");
            }
        }
    }
    assert!(isolated > 1000, "only {isolated} particles far from the fluid");
}

#[test]
fn cells_know_whether_fluid_is_near() {
    check_fluid_near(Dim::Three, 1.0);
    check_fluid_near(Dim::Three, 2.0);
    check_fluid_near(Dim::Two, 1.0);
}

/// The rebuild reorders the particle arrays by copying only the stretches the sort moved. Over
/// sorts of particles that drift across cells, some removed, that must give every array exactly
/// what the full gather `v[perm]` gives; the first sort, from a shuffled order, takes the gather.
#[test]
fn reordering_by_the_moved_stretches_equals_the_full_gather() {
    let (h, n) = (0.013, 4000);
    let cs = 2.0 * h;
    let (min, max) = ([0.0; 3], [0.3, 0.2, 0.17]);
    let mut rng = Rng(7);
    let mut pos = Soa3::default();
    let mut kinds = Vec::new();
    for _ in 0..n {
        pos.push([0, 1, 2].map(|a| min[a] + rng.next() * (max[a] - min[a])));
        kinds.push(if rng.next() < 0.3 { ParticleKind::Boundary } else { ParticleKind::Fluid });
    }
    let mut ids: Vec<u32> = (0..n as u32).collect();
    let mut grid = CellGrid::new(Dim::Three, min, max, cs, cs);
    let mut scratch_u32 = Vec::new();
    let mut scratch_f64 = Vec::new();
    let mut scratch_kind = Vec::new();
    let mut scratch_f32 = Vec::new();
    let mut stretches_used = 0;
    for round in 0..8 {
        // Round 3 removes every 97th particle.
        let remove: Vec<u8> = (0..ids.len()).map(|i| (round == 3 && i % 97 == 5) as u8).collect();
        let (perm, kept) = grid.sort(&pos, &kinds, &remove);
        let perm = perm[..kept].to_vec();
        let want_ids: Vec<u32> = perm.iter().map(|&i| ids[i as usize]).collect();
        let want_pos: Vec<[f64; 3]> = perm.iter().map(|&i| pos.get(i as usize)).collect();
        let r = grid.reorder();
        assert_eq!(r.perm, &perm[..]);
        if round == 0 {
            assert!(r.moved.is_none(), "the first sort, from a shuffled order, moves too many stretches");
        }
        if let Some(moved) = r.moved {
            stretches_used += 1;
            let mut covered = vec![false; kept];
            for m in moved {
                assert_ne!(m.dst, m.src);
                for t in 0..m.len as usize {
                    assert_eq!(perm[m.dst as usize + t], m.src + t as u32);
                    covered[m.dst as usize + t] = true;
                }
            }
            for k in 0..kept {
                assert!(covered[k] || perm[k] == k as u32, "new index {k} holds {} and no stretch says so", perm[k]);
            }
        }
        r.apply(&mut ids, &mut scratch_u32);
        r.apply(&mut kinds, &mut scratch_kind);
        r.apply_soa3(&mut pos, &mut scratch_f64);
        assert_eq!(ids, want_ids, "round {round}");
        assert_eq!((0..kept).map(|k| pos.get(k)).collect::<Vec<_>>(), want_pos, "round {round}");
        grid.finish(&mut scratch_f32);
        // Drift: every particle by up to a hundredth of a cell along each axis (about 1 % change
        // cell), clamped to the box.
        for i in 0..pos.len() {
            let p = pos.get(i);
            pos.set(i, [0, 1, 2].map(|a| (p[a] + (rng.next() - 0.5) * 0.02 * cs).clamp(min[a], max[a])));
        }
    }
    assert_eq!(stretches_used, 7, "of 7 sorts after a drift");
}

/// A point's cell is ⌊(p − origin)/cell⌋ clamped to the grid, as the saturating conversion
/// `((p − origin)/cell as u32).min(dims − 1)` gives it: on and beside cell borders, outside the
/// grid on either side, at ±∞ and for NaN.
#[test]
fn a_point_s_cell_is_its_floor_clamped_to_the_grid() {
    use sph_core::neighbours::GridShape;
    let shape = GridShape { origin: [-1.5, 0.0, 2.0], cell_size: 0.052, dims: [40, 1, 17], reach: 1 };
    let saturating = |p: [f64; 3]| -> [u32; 3] { std::array::from_fn(|a| (((p[a] - shape.origin[a]) / shape.cell_size) as u32).min(shape.dims[a] - 1)) };
    let mut rng = Rng(11);
    let mut values: Vec<f64> = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 0.0, f64::MAX, f64::MIN, 1e300, -1e300];
    for a in [0, 2] {
        for k in 0..=shape.dims[a] + 2 {
            let border = shape.origin[a] + k as f64 * shape.cell_size;
            values.extend([border, border.next_up(), border.next_down(), border - 0.5 * shape.cell_size]);
        }
        values.extend((0..2000).map(|_| shape.origin[a] + (rng.next() * 1.4 - 0.2) * shape.dims[a] as f64 * shape.cell_size));
    }
    for &v in &values {
        for p in [[v, 0.0, v], [v, v, 2.1], [-1.4, 0.3, v]] {
            assert_eq!(shape.coords_of(p), saturating(p), "{p:?}");
        }
    }
}
