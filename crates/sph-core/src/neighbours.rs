//! The neighbour grid: cells over the domain, particles counting-sorted by cell so that each
//! cell's particles are contiguous — fluid first, then boundary, so that a pass that wants only
//! fluid neighbours scans only fluid — and each particle's position relative to its own cell
//! corner in `f32` (see `particles.rs` for why).
//!
//! Cells are numbered x fastest, so the cells of one row (fixed y, z) are contiguous in memory
//! and a run of neighbour cells along x is one range of particles. The neighbours of a particle
//! lie within `reach` cells of its own along each axis (`reach` = ⌈2h / cell size⌉). The solver
//! uses cells of 2h (reach 1): a particle's 3 × 3 rows of 3 cells are 9 contiguous runs of ~120
//! candidates in 3D. Cells of h (reach 2, supported and tested) hold 2.6 times fewer candidates
//! once the rows are trimmed to the support sphere, but their 5 × 5 short rows of ~20 candidates
//! leave the 16-wide scan lanes a third empty, and the dam-break anchor ran 27 % slower with them
//! than with rows of 2h cells (measured, `BENCHMARKS.md`). A pair's distance vector is
//! `posc[a] − posc[b] + (cell_a − cell_b)·cell_size`, the last term exact.

use crate::params::Dim;
use crate::particles::ParticleKind;
use crate::reorder::{MovedRuns, Reorder};
use crate::simd::SimdLevel;
use crate::soa::Soa3;
use rayon::prelude::*;
use std::ops::Range;

/// Where the cells are: a plain value, copied into parallel closures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridShape {
    /// Corner of cell (0, 0, 0), m.
    pub origin: [f64; 3],
    /// Cell edge, m.
    pub cell_size: f64,
    /// Cells along x, y, z (y = 1 in 2D).
    pub dims: [u32; 3],
    /// How many cells away along an axis a neighbour can be: ⌈support / cell_size⌉.
    pub reach: u32,
}

impl GridShape {
    pub fn cell_count(&self) -> usize {
        self.dims[0] as usize * self.dims[1] as usize * self.dims[2] as usize
    }

    /// Cell coordinates of a point, clamped to the grid.
    #[inline]
    pub fn coords_of(&self, p: [f64; 3]) -> [u32; 3] {
        // ⌊(p − origin)/cell⌋ clamped to [0, dims − 1] first (NaN gives 0: `max` returns the
        // other operand), then truncated, which there is the floor: inline and branch-free, where
        // `f64::floor` is a libm call on the baseline target, and a conversion the vector levels
        // compile wide (Rust's saturating `as` stays scalar there). y is 0 in 2D, where
        // dims[1] = 1.
        let c = |a: usize| {
            let t = ((p[a] - self.origin[a]) / self.cell_size).max(0.0).min((self.dims[a] - 1) as f64);
            // SAFETY: t is finite and in [0, dims − 1], which i32 holds.
            unsafe { t.to_int_unchecked::<i32>() as u32 }
        };
        [c(0), c(1), c(2)]
    }

    #[inline]
    pub fn index(&self, c: [u32; 3]) -> u32 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    #[inline]
    pub fn coords(&self, cell: u32) -> [u32; 3] {
        let nx = self.dims[0];
        let nxy = nx * self.dims[1];
        [cell % nx, (cell % nxy) / nx, cell / nxy]
    }

    /// Corner of a cell, m.
    #[inline]
    pub fn corner(&self, c: [u32; 3]) -> [f64; 3] {
        [self.origin[0] + c[0] as f64 * self.cell_size, self.origin[1] + c[1] as f64 * self.cell_size, self.origin[2] + c[2] as f64 * self.cell_size]
    }

    /// Neighbour-cell offsets along axis `a` that stay inside the grid.
    #[inline(always)]
    pub fn span(&self, c: [u32; 3], a: usize) -> Range<i32> {
        let lo = -(c[a].min(self.reach) as i32);
        let hi = (self.dims[a] - 1 - c[a]).min(self.reach) as i32;
        lo..hi + 1
    }
}

/// What [`cell_keys`] reads: one task's particles (positions, m; kinds; removal flags) and the
/// grid.
struct KeyInput<'a> {
    shape: &'a GridShape,
    /// The removal bin's key (twice the cell count).
    bins: usize,
    x: &'a [f64],
    y: &'a [f64],
    z: &'a [f64],
    kind: &'a [ParticleKind],
    remove: &'a [u8],
}

/// What [`cell_keys`] writes: each particle's sort key and its position relative to its cell's
/// corner (m).
struct KeyOutput<'a> {
    keys: &'a mut [u32],
    cx: &'a mut [f32],
    cy: &'a mut [f32],
    cz: &'a mut [f32],
}

/// Each particle's key — 2·cell, + 1 for a boundary particle, the removal bin for one flagged
/// for removal — and its position relative to its cell's corner. A plain loop that the vector
/// levels compile wide: the same divisions and subtractions lane by lane, so the same bits
/// at every level.
#[inline(always)]
fn cell_keys(inp: &KeyInput, out: KeyOutput) {
    let KeyInput { shape, bins, x, y, z, kind, remove } = *inp;
    let KeyOutput { keys, cx, cy, cz } = out;
    // Every slice cut to one length, so that the loop has no bounds checks to keep it scalar.
    let n = keys.len();
    let (x, y, z, kind, remove, cx, cy, cz) = (&x[..n], &y[..n], &z[..n], &kind[..n], &remove[..n], &mut cx[..n], &mut cy[..n], &mut cz[..n]);
    for j in 0..n {
        let c = shape.coords_of([x[j], y[j], z[j]]);
        let cell = shape.index(c);
        keys[j] = if remove[j] != 0 { bins as u32 } else { 2 * cell + (kind[j] != ParticleKind::Fluid) as u32 };
        let o = shape.corner(c);
        cx[j] = (x[j] - o[0]) as f32;
        cy[j] = (y[j] - o[1]) as f32;
        cz[j] = (z[j] - o[2]) as f32;
    }
}

/// [`cell_keys`] compiled for AVX-512 (8 divisions a vector; a one-thread anchor profile had the
/// baseline loop at 1.7 % of the run).
///
/// # Safety
/// The CPU must have AVX-512 F, DQ, VL and BW.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw,avx2")]
unsafe fn cell_keys_avx512(inp: &KeyInput, out: KeyOutput) {
    cell_keys(inp, out)
}

/// [`cell_keys`] compiled for AVX2.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn cell_keys_avx2(inp: &KeyInput, out: KeyOutput) {
    cell_keys(inp, out)
}

#[derive(Clone, Debug)]
pub struct CellGrid {
    pub shape: GridShape,
    /// Bin starts (sorted order): cell `c`'s fluid particles are `cell_start[2c]..cell_start[2c+1]`,
    /// its boundary particles `cell_start[2c+1]..cell_start[2c+2]`. The bin after the last cell,
    /// `cell_start[2n]..cell_start[2n+1]`, holds particles being removed.
    pub cell_start: Vec<u32>,
    /// Cell of each particle, sorted order.
    pub cell: Vec<u32>,
    /// Position relative to the corner of the particle's cell, m, sorted order (after
    /// [`CellGrid::finish`]).
    pub posc: Soa3<f32>,
    /// Per cell: 1 when it or a cell within `reach` of it holds fluid, else 0 (set by
    /// [`CellGrid::finish`]). A particle of a cell with 0 has no fluid neighbour.
    pub fluid_near: Vec<u8>,
    /// Work array of the dilation that computes `fluid_near`.
    near_tmp: Vec<u8>,
    perm: Vec<u32>,
    keys: Vec<u32>,
    counts: Vec<u32>,
    /// The stretches the last sort moved (see `reorder.rs`).
    moved: MovedRuns,
}

impl CellGrid {
    /// A grid covering `[min, max]` with cells of `cell_size`, for neighbours within `support`
    /// (2h), m. Cells smaller than a third of the support are widened to that (the neighbour
    /// scan reaches at most 3 cells away).
    pub fn new(dim: Dim, min: [f64; 3], max: [f64; 3], cell_size: f64, support: f64) -> Self {
        let cell_size = cell_size.max(support / crate::pair_buffer::MAX_REACH as f64);
        let n = |a: usize| (((max[a] - min[a]) / cell_size).floor().max(0.0) as u32) + 1;
        let dims = match dim {
            Dim::Three => [n(0), n(1), n(2)],
            Dim::Two => [n(0), 1, n(2)],
        };
        // The tolerance keeps an exact ratio (cells of h: 2) from rounding up to one cell more.
        let reach = ((support / cell_size) * (1.0 - 1e-12)).ceil().max(1.0) as u32;
        let shape = GridShape { origin: min, cell_size, dims, reach };
        let ncells = shape.cell_count();
        CellGrid {
            shape,
            cell_start: vec![0; 2 * ncells + 2],
            cell: Vec::new(),
            posc: Soa3::default(),
            fluid_near: vec![0; ncells],
            near_tmp: vec![0; ncells],
            perm: Vec::new(),
            keys: Vec::new(),
            counts: vec![0; 2 * ncells + 1],
            moved: MovedRuns::default(),
        }
    }

    pub fn cell_count(&self) -> usize {
        self.shape.cell_count()
    }

    /// Bytes held by the grid's arrays.
    pub fn memory_bytes(&self) -> usize {
        4 * (self.cell_start.capacity() + self.cell.capacity() + self.perm.capacity() + self.keys.capacity() + self.counts.capacity())
            + 4 * (self.posc.x.capacity() + self.posc.y.capacity() + self.posc.z.capacity())
            + self.fluid_near.capacity()
            + self.near_tmp.capacity()
            + self.moved.memory_bytes()
    }

    /// Counting sort by cell, fluid before boundary within each cell. Particle `i` with
    /// `remove[i] != 0` goes to the removal bin after the last cell. Returns the permutation —
    /// new index `k` holds old index `perm[k]` — and the number of particles kept: `perm[kept..]`
    /// is the removal bin. Stable, so the order is deterministic. [`CellGrid::reorder`] gives the
    /// same reordering for the particle arrays.
    pub fn sort(&mut self, pos: &Soa3<f64>, kind: &[ParticleKind], remove: &[u8]) -> (&[u32], usize) {
        let n = pos.len();
        let bins = 2 * self.cell_count();
        let shape = self.shape;
        self.keys.resize(n, 0);
        // Each particle's position relative to its cell's corner, in the old order (reordered
        // with the particles by `finish`).
        self.posc.resize(n, [0.0; 3]);
        const TASK: usize = 4096;
        let (px, py, pz) = self.posc.split_mut();
        let chunks = self.keys.par_chunks_mut(TASK).zip(px.par_chunks_mut(TASK)).zip(py.par_chunks_mut(TASK)).zip(pz.par_chunks_mut(TASK));
        let level = crate::simd::level();
        chunks.enumerate().for_each(|(t, (((keys, cx), cy), cz))| {
            let r = t * TASK..t * TASK + keys.len();
            let inp =
                KeyInput { shape: &shape, bins, x: &pos.x[r.clone()], y: &pos.y[r.clone()], z: &pos.z[r.clone()], kind: &kind[r.clone()], remove: &remove[r] };
            let out = KeyOutput { keys, cx, cy, cz };
            match level {
                // SAFETY: `level` only names instruction sets detected on this CPU.
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx512 => unsafe { cell_keys_avx512(&inp, out) },
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx2 => unsafe { cell_keys_avx2(&inp, out) },
                _ => cell_keys(&inp, out),
            }
        });
        self.counts.iter_mut().for_each(|c| *c = 0);
        // Sorted at the last rebuild, the keys come in runs (a cell's particles that stayed in
        // it): each run is counted, and later placed, as one, where a particle at a time would
        // wait on the store of the last increment of the same bin.
        let keys = &self.keys;
        let run_end = |i: usize| i + keys[i..].iter().position(|&k| k != keys[i]).unwrap_or(n - i);
        let mut i = 0;
        while i < n {
            let j = run_end(i);
            self.counts[keys[i] as usize] += (j - i) as u32;
            i = j;
        }
        let mut acc = 0u32;
        for c in 0..=bins {
            self.cell_start[c] = acc;
            acc += self.counts[c];
            self.counts[c] = self.cell_start[c];
        }
        self.cell_start[bins + 1] = acc;
        self.perm.resize(n, 0);
        self.cell.resize(n, 0);
        let kept = self.cell_start[bins] as usize;
        self.moved.start(n);
        let mut i = 0;
        while i < n {
            let (j, k) = (run_end(i), keys[i]);
            let at = self.counts[k as usize] as usize;
            let len = j - i;
            for (t, p) in self.perm[at..at + len].iter_mut().enumerate() {
                *p = (i + t) as u32;
            }
            // The cell of the new indices (the removal bin's particles get `ncells`, and are
            // dropped by `finish`).
            self.cell[at..at + len].fill(k >> 1);
            if at < kept {
                self.moved.record(at, i, len);
            }
            self.counts[k as usize] += len as u32;
            i = j;
        }
        (&self.perm, kept)
    }

    /// The last sort's reordering of the kept particles, for every per-particle array.
    pub fn reorder(&self) -> Reorder<'_> {
        let kept = self.cell_start[2 * self.cell_count()] as usize;
        Reorder { perm: &self.perm[..kept], moved: self.moved.get() }
    }

    /// Particles in the removal bin (sorted indices) after [`CellGrid::sort`].
    pub fn removal_range(&self) -> Range<usize> {
        let n = 2 * self.cell_count();
        self.cell_start[n] as usize..self.cell_start[n + 1] as usize
    }

    /// All particles of cell `c`: its fluid, then its boundary particles.
    #[inline(always)]
    pub fn cell_range(&self, c: usize) -> Range<usize> {
        self.cell_start[2 * c] as usize..self.cell_start[2 * c + 2] as usize
    }

    /// After the particle arrays were reordered by [`CellGrid::sort`]'s permutation (their
    /// positions unchanged since) and the removal bin dropped: reorder the cell-relative
    /// positions the sort computed in the same way, drop the removed particles' cells (each kept
    /// particle's cell was recorded by the sort), and mark the cells near fluid. `scratch` is a
    /// work buffer (the simulation passes the particle arrays' `f32` one, free at that point).
    pub fn finish(&mut self, scratch: &mut Vec<f32>) {
        let ncells = self.cell_count();
        let kept = self.cell_start[2 * ncells] as usize;
        self.cell_start[2 * ncells + 1] = self.cell_start[2 * ncells];
        debug_assert_eq!(self.cell.len(), self.posc.len(), "finish follows a sort");
        self.cell.truncate(kept);
        let reorder = Reorder { perm: &self.perm[..kept], moved: self.moved.get() };
        reorder.apply_soa3(&mut self.posc, scratch);
        self.mark_fluid_near();
    }

    /// Whether a fluid particle can be within reach of particle `a` (sorted order): its cell is
    /// marked in `fluid_near`. Without it, `a` has no fluid neighbour.
    #[inline(always)]
    pub fn fluid_in_reach(&self, a: usize) -> bool {
        self.fluid_near[self.cell[a] as usize] != 0
    }

    /// `fluid_near`: the cells that hold fluid, dilated by `reach` cells along x, then y, then z
    /// (three passes over the cells, none over the particles).
    fn mark_fluid_near(&mut self) {
        let [nx, ny, nz] = self.shape.dims.map(|d| d as usize);
        let r = self.shape.reach as usize;
        let (near, tmp) = (&mut self.fluid_near, &mut self.near_tmp);
        for (c, t) in tmp.iter_mut().enumerate() {
            *t = (self.cell_start[2 * c + 1] > self.cell_start[2 * c]) as u8;
        }
        // Along one axis (stride `step`, `len` cells along it): out[c] = 1 where inp is 1 within
        // r cells. Cell c = outer·step·len + i·step + inner, i its place along the axis: in each
        // block of step·len cells, moving d cells along the axis is a shift by d·step, so the
        // dilation is a copy and 2r shifted ORs of contiguous slices (vectorised), for every axis.
        let dilate = |inp: &[u8], out: &mut [u8], step: usize, len: usize| {
            for (src, dst) in inp.chunks_exact(step * len).zip(out.chunks_exact_mut(step * len)) {
                dst.copy_from_slice(src);
                for d in 1..=r.min(len - 1) {
                    let k = d * step;
                    dst[k..].iter_mut().zip(&src[..src.len() - k]).for_each(|(o, &i)| *o |= i);
                    let m = dst.len() - k;
                    dst[..m].iter_mut().zip(&src[k..]).for_each(|(o, &i)| *o |= i);
                }
            }
        };
        dilate(tmp, near, 1, nx);
        dilate(near, tmp, nx, ny);
        dilate(tmp, near, nx * ny, nz);
    }

    /// Call `f(range, fluid_end, offset)` for cell `cell` and each cell within `reach` of it that
    /// holds particles: `range` its particles, fluid ones in `range.start..fluid_end`, and
    /// `offset` = (cell − neighbour cell)·cell_size, the vector to add to `posc[a] − posc[b]` to
    /// get r_ab.
    #[inline(always)]
    pub fn for_each_neighbour_cell(&self, cell: u32, mut f: impl FnMut(Range<usize>, usize, [f32; 3])) {
        let s = &self.shape;
        let c = s.coords(cell);
        let cs = s.cell_size as f32;
        for dz in s.span(c, 2) {
            for dy in s.span(c, 1) {
                let row = s.index([0, (c[1] as i32 + dy) as u32, (c[2] as i32 + dz) as u32]) as i32;
                for dx in s.span(c, 0) {
                    let nb = (row + c[0] as i32 + dx) as usize;
                    let r = self.cell_range(nb);
                    if !r.is_empty() {
                        f(r, self.cell_start[2 * nb + 1] as usize, [-(dx as f32) * cs, -(dy as f32) * cs, -(dz as f32) * cs]);
                    }
                }
            }
        }
    }

    /// As [`CellGrid::for_each_neighbour_cell`], for only the cells of the grid that can hold a
    /// point within `radius` (m) of particle `a`: along each axis, from −⌈(radius − x)/cs⌉ to
    /// ⌈(x + radius − cs)/cs⌉ cells, x the particle's position in its cell (about 5 of the 27
    /// neighbour cells in 3D for radius 1.25 dp and cells of 2h).
    #[inline]
    pub fn for_each_cell_within(&self, a: usize, radius: f32, mut f: impl FnMut(Range<usize>, usize, [f32; 3])) {
        let s = &self.shape;
        let c = s.coords(self.cell[a]);
        let x = self.posc.get(a);
        let cs = s.cell_size as f32;
        let span = |k: usize| {
            let lo = if x[k] < radius { -(((radius - x[k]) / cs).ceil() as i32).min(c[k] as i32) } else { 0 };
            let hi = if x[k] + radius > cs { (((x[k] + radius - cs) / cs).ceil() as i32).min((s.dims[k] - 1 - c[k]) as i32) } else { 0 };
            lo..hi + 1
        };
        for dz in span(2) {
            for dy in span(1) {
                for dx in span(0) {
                    let nb = s.index([(c[0] as i32 + dx) as u32, (c[1] as i32 + dy) as u32, (c[2] as i32 + dz) as u32]) as usize;
                    let r = self.cell_range(nb);
                    if !r.is_empty() {
                        f(r, self.cell_start[2 * nb + 1] as usize, [-(dx as f32) * cs, -(dy as f32) * cs, -(dz as f32) * cs]);
                    }
                }
            }
        }
    }

    /// Call `f(range)` for the fluid particles of the cells that can hold fluid within 2h of
    /// point `p`.
    pub fn for_each_fluid_near(&self, p: [f64; 3], mut f: impl FnMut(Range<usize>)) {
        let c = self.shape.coords_of(p);
        self.for_each_neighbour_cell(self.shape.index(c), |r, fe, _| f(r.start..fe));
    }
}
