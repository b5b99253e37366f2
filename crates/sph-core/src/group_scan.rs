//! The candidate scan shared by a group of fluid particles (or DBC wall particles, or mDBC ghost
//! nodes): those of one quarter of one cell (the halves along x and along z) are scanned for
//! together, once, keeping every candidate within 2h of the group's bounding box; each member
//! then keeps its own neighbours from that short list.
//!
//! A particle's own scan ([`Neighbours::gather`]) reads the rows of 3 × 3 × 3 cells of 2h
//! around it (about 1,100 particles in the bulk at coefh 1, trimmed to the cells its sphere can
//! reach) to keep about 175. The box of a quarter is at most h × 2h × h. In the 3D dam break at
//! dp = 0.015 (coefh 1), a fluid group has 8.6 members on average, and its list about 300
//! candidates, which each member filters to its ~160 neighbours; an mDBC ghost group has 7.4
//! members, 170 candidates and 104 neighbours each.
//!
//! The result is the particle's own scan, bit for bit: the group scan visits the same rows in
//! the same order, each trimmed to the cells that the box can reach (a superset of those that
//! the member's sphere reaches), and keeps a superset of the member's neighbours in index order;
//! it lists each candidate placed in the frame of the group's cell (the members' cell) by the
//! operations with which [`Neighbours::gather`] places it, and the member's filter computes
//! r_ab = p − that and r² as its own scan at the same level does, and keeps r² < (2h)². A candidate
//! the member's own scan trims away lies beyond 2h by the trim's margin, so the filter drops it
//! too. Neighbours past the buffer's flush point (more than `CAP − L` of them) would be
//! batched differently, so a member with that many falls back to its own scan, as does a group
//! whose list would overflow.
//!
//! AVX-512 (compress-stores) and AVX2 (left-packing permutes, [`PACK8`]); the baseline scans per
//! particle.

use crate::neighbours::CellGrid;
use crate::pair_buffer::{fluid_run, scan, Neighbours, RowTrim, CAP, L};
#[cfg(target_arch = "x86_64")]
use crate::pair_buffer::{in_cell_frame_avx2, in_cell_frame_avx512, load8_avx2, Avx2Half, PACK8};

/// Capacity of a group's candidate list; a group with more falls back to per-particle scans.
pub(crate) const GROUP_CAP: usize = 2048;

thread_local! {
    /// Each thread's list (33 KB), made once rather than zeroed for every task.
    static GROUPS: std::cell::RefCell<Box<GroupCandidates>> = std::cell::RefCell::new(Box::new(GroupCandidates::new()));
}

/// Run `f` with this thread's group list (not re-entrant: `f` must not call it again).
pub(crate) fn with_group_candidates<R>(f: impl FnOnce(&mut GroupCandidates) -> R) -> R {
    GROUPS.with(|g| f(&mut g.borrow_mut()))
}

/// The candidates of one group, in scan order: for candidate q of row (dy, dz) whose cell is
/// dx cells along x from the group's, its index and its position in the frame of the group's
/// cell, (x + dx·cs, y + dy·cs, z + dz·cs) (m; cs the cell size; x, y, z relative to the corner
/// of q's own cell), computed as the point scan computes it, so that a member at p (relative to
/// the corner of the group's cell) has r_ab = p − that, the bits of its own scan's.
pub(crate) struct GroupCandidates {
    idx: [u32; GROUP_CAP + L],
    x: [f32; GROUP_CAP + L],
    y: [f32; GROUP_CAP + L],
    z: [f32; GROUP_CAP + L],
    n: usize,
}

impl GroupCandidates {
    pub fn new() -> Self {
        let z = [0.0; GROUP_CAP + L];
        GroupCandidates { idx: [0; GROUP_CAP + L], x: z, y: z, z, n: 0 }
    }

    /// Scan the neighbour rows of cell `cell` for the candidates within 2h (`support2` = (2h)²,
    /// m², with a relative margin of 1e-4) of the box `lo`..`hi` (m, relative to the cell's
    /// corner); with `FLUID_ONLY`, the cells' fluid runs only, merged as
    /// [`Neighbours::gather`] merges them. Rows and cells are trimmed by the [`RowTrim`] that
    /// `gather` trims a point's by, given the box. Returns
    /// false, the list unusable, when the candidates overflow [`GROUP_CAP`]. `SCAN` is the
    /// instruction level ([`scan`]: AVX-512 or AVX2).
    ///
    /// # Safety
    /// The CPU must have the instructions `SCAN` names (AVX-512 F, BW, VL; or AVX2) and POPCNT.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub unsafe fn scan_box<const FLUID_ONLY: bool, const SCAN: u8>(&mut self, g: &CellGrid, lo: [f32; 3], hi: [f32; 3], cell: u32, support2: f32) -> bool {
        let cs = g.shape.cell_size as f32;
        let t = RowTrim::new(g, lo, hi, cell, support2);
        let mut row = BoxRow { lo, hi, keep2: support2 * (1.0 + 1e-4), cs, base: 0, ty: 0.0, tz: 0.0 };
        self.n = 0;
        for dz in t.spans[2].clone() {
            for dy in t.spans[1].clone() {
                let Some((base, first, last)) = t.row(dy, dz) else {
                    continue;
                };
                // The row's offsets, computed as the point scan computes them.
                row.base = base;
                row.ty = dy as f32 * cs;
                row.tz = dz as f32 * cs;
                if FLUID_ONLY {
                    let mut k = first;
                    while k <= last {
                        let (start, end, next) = fluid_run(g, k, last);
                        if start < end && !self.scan_run::<SCAN>(g, &row, start, end) {
                            return false;
                        }
                        k = next;
                    }
                } else if !self.scan_run::<SCAN>(g, &row, g.cell_start[2 * first] as usize, g.cell_start[2 * last + 2] as usize) {
                    return false;
                }
            }
        }
        true
    }

    /// Keep the candidates `start..end` of one row that lie within reach of the box; false on
    /// overflow.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn scan_run<const SCAN: u8>(&mut self, g: &CellGrid, r: &BoxRow, start: usize, end: usize) -> bool {
        let mut b = start;
        while b < end {
            if self.n > GROUP_CAP - L {
                return false;
            }
            let count = (end - b).min(L);
            if SCAN == scan::AVX512 {
                self.box_batch_avx512(g, r, b, count);
            } else {
                self.box_batch_avx2(g, r, b, count.min(8));
                if count > 8 {
                    self.box_batch_avx2(g, r, b + 8, count - 8);
                }
            }
            b += count;
        }
        true
    }

    /// The candidates `b..b + count` (count ≤ 16) against the box, 16 lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,popcnt")]
    #[inline]
    unsafe fn box_batch_avx512(&mut self, g: &CellGrid, r: &BoxRow, b: usize, count: usize) {
        use std::arch::x86_64::*;
        let live: __mmask16 = if count >= 16 { 0xffff } else { (1u32 << count) as u16 - 1 };
        let x = _mm512_maskz_loadu_ps(live, g.posc.x.as_ptr().add(b));
        let y = _mm512_maskz_loadu_ps(live, g.posc.y.as_ptr().add(b));
        let z = _mm512_maskz_loadu_ps(live, g.posc.z.as_ptr().add(b));
        let cb = _mm512_maskz_loadu_epi32(live, g.cell.as_ptr().add(b) as *const i32);
        // The candidate in the frame of the group's cell, and its distance to the box.
        let p = in_cell_frame_avx512([x, y, z], cb, r.base, r.cs, r.ty, r.tz);
        let e = |a: usize| {
            let (lo, hi) = (_mm512_set1_ps(r.lo[a]), _mm512_set1_ps(r.hi[a]));
            _mm512_max_ps(_mm512_max_ps(_mm512_sub_ps(lo, p[a]), _mm512_sub_ps(p[a], hi)), _mm512_setzero_ps())
        };
        let (ex, ey, ez) = (e(0), e(1), e(2));
        let d2 = _mm512_fmadd_ps(ez, ez, _mm512_fmadd_ps(ey, ey, _mm512_mul_ps(ex, ex)));
        let keep = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(live, d2, _mm512_set1_ps(r.keep2));
        let ids = _mm512_add_epi32(_mm512_set1_epi32(b as i32), _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
        let n = self.n;
        _mm512_storeu_si512(self.idx.as_mut_ptr().add(n) as *mut _, _mm512_maskz_compress_epi32(keep, ids));
        _mm512_storeu_ps(self.x.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, p[0]));
        _mm512_storeu_ps(self.y.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, p[1]));
        _mm512_storeu_ps(self.z.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, p[2]));
        self.n = n + keep.count_ones() as usize;
    }

    /// The candidates `b..b + count` (count ≤ 8) against the box, 8 lanes, left-packed by
    /// [`PACK8`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline]
    unsafe fn box_batch_avx2(&mut self, g: &CellGrid, r: &BoxRow, b: usize, count: usize) {
        use std::arch::x86_64::*;
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        // The lanes past `count` are dropped from `keep` below.
        let (x, y, z, cb) = load8_avx2(&g.posc.x, &g.posc.y, &g.posc.z, &g.cell, b, count);
        let p = in_cell_frame_avx2([x, y, z], cb, _mm256_set1_epi32(r.base as i32), _mm256_set1_ps(r.cs), _mm256_set1_ps(r.ty), _mm256_set1_ps(r.tz));
        let e = |a: usize| {
            let (lo, hi) = (_mm256_set1_ps(r.lo[a]), _mm256_set1_ps(r.hi[a]));
            _mm256_max_ps(_mm256_max_ps(_mm256_sub_ps(lo, p[a]), _mm256_sub_ps(p[a], hi)), _mm256_setzero_ps())
        };
        let (ex, ey, ez) = (e(0), e(1), e(2));
        let d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ex, ex), _mm256_mul_ps(ey, ey)), _mm256_mul_ps(ez, ez));
        let keep = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(d2, _mm256_set1_ps(r.keep2))) as u32 & ((1u32 << count) - 1);
        let perm = _mm256_loadu_si256(PACK8[keep as usize].as_ptr() as *const __m256i);
        let ids = _mm256_add_epi32(_mm256_set1_epi32(b as i32), lanes);
        let n = self.n;
        _mm256_storeu_si256(self.idx.as_mut_ptr().add(n) as *mut __m256i, _mm256_permutevar8x32_epi32(ids, perm));
        _mm256_storeu_ps(self.x.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(p[0], perm));
        _mm256_storeu_ps(self.y.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(p[1], perm));
        _mm256_storeu_ps(self.z.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(p[2], perm));
        self.n = n + keep.count_ones() as usize;
    }

    /// Fill `nb` with the neighbours of the member at `p` (m, relative to the corner of the
    /// group's cell): the candidates with r² < `support2`, in list order, r_ab and r² computed
    /// as the member's own scan at level `SCAN` computes them (`Neighbours::scan_avx512`, with
    /// FMA; `Neighbours::scan_avx2`, without). Returns false when the member has more than
    /// `CAP − L` neighbours (its own scan would have flushed the buffer part-way): `nb` is then
    /// incomplete and the member must scan for itself. Does not pad.
    ///
    /// The loop is a function of its own, not inlined into the pair pass that calls it, so that
    /// its registers are not the pass's: inlined, the pass's live values pushed the list's
    /// pointers, the buffer's count and vector temporaries out to the stack inside the loop
    /// (one thread, the anchor to 0.05 s: 11 % less CPU time with AVX-512, within the noise
    /// with AVX2; BENCHMARKS.md). The compiler inlined the AVX-512 loop despite
    /// `#[inline(never)]`, so it is called through a pointer it cannot see through.
    ///
    /// # Safety
    /// The CPU must have the instructions `SCAN` names and POPCNT.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub unsafe fn keep_within<const SCAN: u8>(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours) -> bool {
        if SCAN == scan::AVX512 {
            // `black_box` hides which function the pointer holds, which keeps the call a call.
            let f: unsafe fn(&Self, [f32; 3], f32, &mut Neighbours) -> bool = Self::keep_within_avx512;
            std::hint::black_box(f)(self, p, support2, nb)
        } else {
            self.keep_within_avx2(p, support2, nb)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,popcnt")]
    #[inline(never)]
    unsafe fn keep_within_avx512(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours) -> bool {
        self.keep_within_at::<{ scan::AVX512 }>(p, support2, nb)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline(never)]
    unsafe fn keep_within_avx2(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours) -> bool {
        self.keep_within_at::<{ scan::AVX2 }>(p, support2, nb)
    }

    /// The loop of [`Self::keep_within`], compiled into each level's function.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn keep_within_at<const SCAN: u8>(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours) -> bool {
        nb.n = 0;
        let mut b = 0;
        while b < self.n {
            if nb.n > CAP - L {
                return false;
            }
            let count = (self.n - b).min(L);
            if SCAN == scan::AVX512 {
                self.keep_batch_avx512(p, support2, nb, b, count);
            } else {
                self.keep_batch_avx2(p, support2, nb, b, count.min(8));
                if count > 8 {
                    self.keep_batch_avx2(p, support2, nb, b + 8, count - 8);
                }
            }
            b += count;
        }
        nb.n <= CAP - L
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,popcnt")]
    #[inline]
    unsafe fn keep_batch_avx512(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours, b: usize, count: usize) {
        use std::arch::x86_64::*;
        let live: __mmask16 = if count >= 16 { 0xffff } else { (1u32 << count) as u16 - 1 };
        let q = _mm512_maskz_loadu_epi32(live, self.idx.as_ptr().add(b) as *const i32);
        let x = _mm512_maskz_loadu_ps(live, self.x.as_ptr().add(b));
        let y = _mm512_maskz_loadu_ps(live, self.y.as_ptr().add(b));
        let z = _mm512_maskz_loadu_ps(live, self.z.as_ptr().add(b));
        let rx = _mm512_sub_ps(_mm512_set1_ps(p[0]), x);
        let ry = _mm512_sub_ps(_mm512_set1_ps(p[1]), y);
        let rz = _mm512_sub_ps(_mm512_set1_ps(p[2]), z);
        let r2 = _mm512_fmadd_ps(rz, rz, _mm512_fmadd_ps(ry, ry, _mm512_mul_ps(rx, rx)));
        let keep = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(live, r2, _mm512_set1_ps(support2));
        nb.push_avx512(keep, q, [rx, ry, rz]);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline]
    unsafe fn keep_batch_avx2(&self, p: [f32; 3], support2: f32, nb: &mut Neighbours, b: usize, count: usize) {
        use std::arch::x86_64::*;
        // Plain loads: the arrays run L entries past any list, and the lanes past `count` are
        // dropped from `keep` below.
        let q = _mm256_loadu_si256(self.idx.as_ptr().add(b) as *const __m256i);
        let x = _mm256_loadu_ps(self.x.as_ptr().add(b));
        let y = _mm256_loadu_ps(self.y.as_ptr().add(b));
        let z = _mm256_loadu_ps(self.z.as_ptr().add(b));
        let rx = _mm256_sub_ps(_mm256_set1_ps(p[0]), x);
        let ry = _mm256_sub_ps(_mm256_set1_ps(p[1]), y);
        let rz = _mm256_sub_ps(_mm256_set1_ps(p[2]), z);
        let r2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(rx, rx), _mm256_mul_ps(ry, ry)), _mm256_mul_ps(rz, rz));
        let keep = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(r2, _mm256_set1_ps(support2))) as u32 & ((1u32 << count) - 1);
        nb.push_avx2(Avx2Half { r: [rx, ry, rz], keep }, q);
    }
}

/// The box and one row's constants.
#[derive(Clone, Copy)]
struct BoxRow {
    /// The group's bounding box, m, relative to its cell's corner.
    lo: [f32; 3],
    hi: [f32; 3],
    /// (2h)² with its margin, m².
    keep2: f32,
    /// Cell size, m.
    cs: f32,
    /// The row's cell at dx = 0, and dy·cs, dz·cs (m).
    base: u32,
    ty: f32,
    tz: f32,
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    //! Each member's neighbours from the group list are its own scan's at the same level
    //! (AVX-512, AVX2), entry for entry and bit for bit, on random particles (a quarter of them
    //! on cell borders), with cells of 2h and of h, all-particle and fluid-only, in 2D and 3D.
    use super::*;
    use crate::pair_buffer::tests::random_grid;
    use crate::pair_buffer::{scan, Pad, PairPass};
    use crate::particles::ParticleKind;
    use crate::simd::{self, SimdLevel};
    use crate::Dim;

    /// Every entry a gather hands over, before padding is told apart: (index, r bits).
    struct Record<const FLUID: bool>(Vec<(u32, [u32; 3])>);

    impl<const FLUID: bool> PairPass for Record<FLUID> {
        const FLUID_ONLY: bool = FLUID;
        fn pairs(&mut self, nb: &Neighbours) {
            for k in 0..nb.n {
                self.0.push((nb.idx[k], [nb.rx[k].to_bits(), nb.ry[k].to_bits(), nb.rz[k].to_bits()]));
            }
        }
    }

    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
    unsafe fn compare_avx512<const FLUID: bool>(g: &CellGrid, kind: &[ParticleKind], support2: f32) -> (usize, usize) {
        compare::<FLUID, { scan::AVX512 }>(g, kind, support2)
    }

    #[target_feature(enable = "avx2,fma,popcnt")]
    unsafe fn compare_avx2<const FLUID: bool>(g: &CellGrid, kind: &[ParticleKind], support2: f32) -> (usize, usize) {
        compare::<FLUID, { scan::AVX2 }>(g, kind, support2)
    }

    /// Members compared, and members that had to scan for themselves (more than CAP − L
    /// neighbours, or the group's list overflowed).
    #[inline(always)]
    unsafe fn compare<const FLUID: bool, const SCAN: u8>(g: &CellGrid, kind: &[ParticleKind], support2: f32) -> (usize, usize) {
        let mut gc = Box::new(GroupCandidates::new());
        let mut nb = Neighbours::new();
        let (mut same, mut own) = (0, 0);
        let half = (0.5 * g.shape.cell_size) as f32;
        for cell in 0..g.cell_count() {
            // The members of one cell by quarter, as `interaction::cell_groups` groups them.
            let run = if FLUID { g.cell_start[2 * cell + 1]..g.cell_start[2 * cell + 2] } else { g.cell_start[2 * cell]..g.cell_start[2 * cell + 1] };
            for q in 0..4 {
                let members: Vec<usize> = run
                    .clone()
                    .map(|m| m as usize)
                    .filter(|&m| (g.posc.x[m] >= half) as usize | ((g.posc.z[m] >= half) as usize) << 1 == q)
                    .filter(|&m| !FLUID || kind[m] == ParticleKind::Boundary)
                    .collect();
                if members.is_empty() {
                    continue;
                }
                let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
                for &m in &members {
                    for a in 0..3 {
                        lo[a] = lo[a].min(g.posc.get(m)[a]);
                        hi[a] = hi[a].max(g.posc.get(m)[a]);
                    }
                }
                let listed = gc.scan_box::<FLUID, SCAN>(g, lo, hi, cell as u32, support2);
                for &m in &members {
                    let mut rec = Record::<FLUID>(Vec::new());
                    let mut mine = Neighbours::new();
                    mine.gather::<_, SCAN>(g, g.posc.get(m), g.cell[m], support2, 0, Pad { index: m as u32, r: 0.0 }, &mut rec);
                    if listed && gc.keep_within::<SCAN>(g.posc.get(m), support2, &mut nb) {
                        let from_list: Vec<(u32, [u32; 3])> =
                            (0..nb.n).map(|k| (nb.idx[k], [nb.rx[k].to_bits(), nb.ry[k].to_bits(), nb.rz[k].to_bits()])).collect();
                        assert!(from_list == rec.0, "particle {m}: the group list's neighbours differ from its own scan's");
                        same += 1;
                    } else {
                        // Only a member whose own scan flushed its buffer part-way, or one of a
                        // group too large for the list, scans for itself.
                        assert!(!listed || rec.0.len() > CAP - L, "particle {m} fell back with {} neighbours", rec.0.len());
                        own += 1;
                    }
                }
            }
        }
        (same, own)
    }

    /// `n` random particles in a box; returns the members compared and fallen back, all-particle
    /// and fluid-only.
    fn check(dim: Dim, cells_per_support: f64, n: usize, support: f64) -> [(usize, usize); 2] {
        let seed = 0x2545f4914f6cdd1du64 ^ cells_per_support.to_bits() ^ n as u64;
        let (g, _, sorted_kind) = random_grid(dim, cells_per_support, n, support, seed, true);
        let s2 = (support * support) as f32;
        // SAFETY: each level only where the CPU has it; AVX2 first, the AVX-512 result returned
        // where there is one.
        let avx2 = unsafe { [compare_avx2::<false>(&g, &sorted_kind, s2), compare_avx2::<true>(&g, &sorted_kind, s2)] };
        if simd::level() == SimdLevel::Avx512 {
            let avx512 = unsafe { [compare_avx512::<false>(&g, &sorted_kind, s2), compare_avx512::<true>(&g, &sorted_kind, s2)] };
            // The same groups at either level; only the scans' arithmetic differs.
            assert_eq!(avx512.map(|r| r.0 + r.1), avx2.map(|r| r.0 + r.1));
            return avx512;
        }
        avx2
    }

    fn vector() -> bool {
        let yes = simd::level() >= SimdLevel::Avx2;
        if !yes {
            println!("this CPU has neither AVX2 nor AVX-512: the grouped scan is not used here, nothing to compare");
        }
        yes
    }

    #[test]
    fn group_list_gives_each_member_its_own_neighbours_3d() {
        if !vector() {
            return;
        }
        for cps in [2.0, 1.0] {
            let [(a, a_own), (f, f_own)] = check(Dim::Three, cps, 4000, 0.026);
            println!("3D, {cps} cells per 2h: {a} fluid and {f} fluid-only members compared");
            assert!(a > 2000 && f > 1000 && a_own == 0 && f_own == 0, "{a} + {a_own}, {f} + {f_own}");
        }
        // Dense enough that some members have more than CAP − L neighbours and some groups
        // overflow the list: those scan for themselves.
        let [(a, a_own), _] = check(Dim::Three, 2.0, 12000, 0.06);
        println!("3D, dense: {a} members compared, {a_own} scanned for themselves");
        assert!(a > 0 && a_own > 0, "{a} + {a_own}");
    }

    #[test]
    fn group_list_gives_each_member_its_own_neighbours_2d() {
        if !vector() {
            return;
        }
        for cps in [2.0, 1.0] {
            let [(a, a_own), (f, f_own)] = check(Dim::Two, cps, 2500, 0.008);
            println!("2D, {cps} cells per 2h: {a} fluid and {f} fluid-only members compared");
            assert!(a > 1500 && f > 200 && a_own == 0 && f_own == 0, "{a} + {a_own}, {f} + {f_own}");
        }
    }
}
