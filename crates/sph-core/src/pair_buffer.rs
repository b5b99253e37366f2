//! The buffer of a point's neighbours within 2h — index and distance vector r = x_point − x_b —
//! filled by a branch-free scan of the neighbour cells (16 candidates at a time with AVX-512
//! compress instructions, 8 at a time with AVX2 left-packing permutes, one at a time otherwise),
//! then handed to a pair pass that runs over it in L independent lanes.
//! Used by the interaction pass (the point is a particle) and by mDBC (the point is a ghost node).

use crate::neighbours::CellGrid;

/// Lanes of the pair loops.
pub(crate) const L: usize = 16;
/// Capacity of the buffer (a multiple of L); more neighbours are processed in batches.
pub(crate) const CAP: usize = 512;
/// The largest `GridShape::reach` the scan supports (the solver's cells of h need 2).
pub(crate) const MAX_REACH: usize = 3;

/// Which candidate scan [`Neighbours::gather`] compiles in: the `SCAN` const parameter of the
/// pair passes, set by the function that enables the matching instruction set. The scalar and
/// AVX2 scans keep the same neighbours in the same order with the same bits; AVX-512 computes
/// r² with FMA, so it may differ from them for a candidate at 2h to the last bit (where every
/// kernel term is below 1e-20 of its peak).
pub(crate) mod scan {
    pub const SCALAR: u8 = 0;
    pub const AVX2: u8 = 1;
    pub const AVX512: u8 = 2;
}

// The AVX2 scan splits a batch of L candidates into two halves of 8 lanes.
const _: () = assert!(L == 16);

/// What fills the buffer past the last neighbour, up to a multiple of L: an index to read (any
/// particle of the stage) and a distance |r| for which every pair term vanishes (0 for a
/// particle's own index, or anything beyond 2h).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pad {
    pub index: u32,
    pub r: f32,
}

/// One row of candidates as the scans see it: the grid's cell-relative positions and cells, and
/// the row's constants — `base`, the row's cell at dx = 0 (dy, dz cells from the point's), `ty` =
/// dy·cs and `tz` = dz·cs (m; `cs` the cell size), and `point`, relative to the corner of its own
/// cell (m). A candidate q is first placed in the frame of the point's cell, (x[q] −
/// (base − cell[q])·cs, y[q] + ty, z[q] + tz), and r_ab is the point minus that; kept when r² <
/// `support2` (m²). The group scan (`group_scan.rs`) lists candidates in that frame, placed by the
/// same function at each vector level ([`in_cell_frame_avx512`], [`in_cell_frame_avx2`]), so that a
/// member's r_ab from the list has the bits of its own scan's.
#[derive(Clone, Copy)]
struct Row<'a> {
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
    cell: &'a [u32],
    base: u32,
    point: [f32; 3],
    ty: f32,
    tz: f32,
    cs: f32,
    support2: f32,
}

/// Which cells of each neighbour row a box `lo`..`hi` (a point when lo = hi; m, relative to the
/// corner of its cell) can reach within 2h: the rows of the 3 × 3 (or 5 × 5, 7 × 7) block,
/// each trimmed to the cells whose slab lies within 2h of the box, rows out of reach skipped.
/// Shared by the point scan ([`Neighbours::gather`]) and the group scan (`group_scan.rs`), so
/// that a box's rows and cells always hold those of every point inside it.
pub(crate) struct RowTrim {
    /// Neighbour-cell offsets along each axis that stay inside the grid.
    pub spans: [std::ops::Range<i32>; 3],
    c: [u32; 3],
    shape: crate::neighbours::GridShape,
    reach2: f32,
    /// Squared distance from the box to the slab of cells at offset d along each axis, for d in
    /// −REACH..=REACH (index d + REACH); a slab out of the grid gets ∞.
    gap2: [[f32; 2 * MAX_REACH + 1]; 3],
}

impl RowTrim {
    #[inline(always)]
    pub fn new(g: &CellGrid, lo: [f32; 3], hi: [f32; 3], cell: u32, support2: f32) -> Self {
        let s = g.shape;
        let c = s.coords(cell);
        let cs = s.cell_size as f32;
        let spans = [s.span(c, 0), s.span(c, 1), s.span(c, 2)];
        let mut gap2 = [[f32::INFINITY; 2 * MAX_REACH + 1]; 3];
        for a in 0..3 {
            for d in spans[a].clone() {
                let gap = if d < 0 {
                    lo[a] + (-d - 1) as f32 * cs
                } else if d > 0 {
                    d as f32 * cs - hi[a]
                } else {
                    0.0
                };
                gap2[a][(d + MAX_REACH as i32) as usize] = gap * gap;
            }
        }
        // A hair wider than 2h, so that rounding never drops a pair the r² test would keep.
        RowTrim { spans, c, shape: s, reach2: support2 * (1.0 + 1e-5), gap2 }
    }

    #[inline(always)]
    fn at(&self, a: usize, d: i32) -> f32 {
        self.gap2[a][(d + MAX_REACH as i32) as usize]
    }

    /// Row (dy, dz): its cell at dx = 0, and its first and last cells within reach; `None` when
    /// the row is out of reach.
    #[inline(always)]
    pub fn row(&self, dy: i32, dz: i32) -> Option<(u32, usize, usize)> {
        let w2 = self.reach2 - (self.at(2, dz) + self.at(1, dy));
        if w2 <= 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (self.spans[0].start, self.spans[0].end - 1);
        while lo <= hi && self.at(0, lo) >= w2 {
            lo += 1;
        }
        while hi > lo && self.at(0, hi) >= w2 {
            hi -= 1;
        }
        if lo > hi {
            return None;
        }
        let c = self.c;
        let base = self.shape.index([c[0], (c[1] as i32 + dy) as u32, (c[2] as i32 + dz) as u32]);
        Some((base, (base as i32 + lo) as usize, (base as i32 + hi) as usize))
    }
}

/// The fluid run of cell `k` of a row that ends at cell `last`, extended over the next cells
/// while no boundary particle lies between: (start, end, the cell after it).
#[inline(always)]
pub(crate) fn fluid_run(g: &CellGrid, mut k: usize, last: usize) -> (usize, usize, usize) {
    let start = g.cell_start[2 * k] as usize;
    let mut end = g.cell_start[2 * k + 1] as usize;
    while k < last && g.cell_start[2 * k + 2] as usize == end {
        k += 1;
        end = g.cell_start[2 * k + 1] as usize;
    }
    (start, end, k + 1)
}

/// The kept neighbours of one particle: index and r_ab, padded to a multiple of L.
pub(crate) struct Neighbours {
    pub idx: [u32; CAP + L],
    pub rx: [f32; CAP + L],
    pub ry: [f32; CAP + L],
    pub rz: [f32; CAP + L],
    pub n: usize,
}

thread_local! {
    /// Each thread's neighbour buffer (8.4 KB), made once rather than zeroed for every task.
    static BUFFER: std::cell::RefCell<Box<Neighbours>> = std::cell::RefCell::new(Box::new(Neighbours::new()));
}

/// Run `f` with this thread's neighbour buffer (not re-entrant: `f` must not call it again, nor
/// anything that could run another task of the same pass on this thread). Every scan starts by
/// emptying the buffer and every pass reads only what its scan wrote, so what a buffer held
/// before changes nothing.
pub(crate) fn with_neighbours<R>(f: impl FnOnce(&mut Neighbours) -> R) -> R {
    BUFFER.with(|b| f(&mut b.borrow_mut()))
}

/// What runs over a full (or the final) buffer of kept neighbours.
pub(crate) trait PairPass {
    /// Scan only the cells' fluid particles.
    const FLUID_ONLY: bool;
    fn pairs(&mut self, nb: &Neighbours);
}

impl Neighbours {
    pub fn new() -> Self {
        Neighbours { idx: [0; CAP + L], rx: [0.0; CAP + L], ry: [0.0; CAP + L], rz: [0.0; CAP + L], n: 0 }
    }

    /// Phase 1 around a point (a particle, or an mDBC ghost node) at `point` relative to the
    /// corner of cell `cell`: keep the candidates within 2h (and, for `P::FLUID_ONLY`, fluid)
    /// whose index is `from` or above (0: all of them; a particle's index + 1: the pairs it owns
    /// in the interaction pass, each pair once);
    /// hand the buffer to `pass` whenever it is nearly full and once at the end, padded to a
    /// multiple of L with `pad` (entries whose every pair term is exactly 0). No closures:
    /// everything here inlines into the vectorised caller. `SCAN` selects the candidate scan
    /// (see [`scan`]).
    ///
    /// The candidates are read row by row (cells along x at fixed y, z: contiguous in memory),
    /// each row trimmed to the cells that the sphere of radius 2h around the point reaches, and
    /// rows the sphere misses skipped. A fluid-only pass reads each cell's fluid run, merging the
    /// runs of consecutive cells that hold no boundary particle.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn gather<P: PairPass, const SCAN: u8>(&mut self, g: &CellGrid, point: [f32; 3], cell: u32, support2: f32, from: usize, pad: Pad, pass: &mut P) {
        let cs = g.shape.cell_size as f32;
        let t = RowTrim::new(g, point, point, cell, support2);
        self.n = 0;
        for dz in t.spans[2].clone() {
            for dy in t.spans[1].clone() {
                let Some((base, first, last)) = t.row(dy, dz) else {
                    continue;
                };
                let (ty, tz) = (dy as f32 * cs, dz as f32 * cs);
                let row = Row { x: &g.posc.x, y: &g.posc.y, z: &g.posc.z, cell: &g.cell, base, point, ty, tz, cs, support2 };
                if P::FLUID_ONLY {
                    let mut k = first;
                    while k <= last {
                        let (start, end, next) = fluid_run(g, k, last);
                        let start = start.max(from);
                        if start < end {
                            self.scan_range::<P, SCAN>(&row, start, end, pad, pass);
                        }
                        k = next;
                    }
                } else {
                    let start = (g.cell_start[2 * first] as usize).max(from);
                    let end = g.cell_start[2 * last + 2] as usize;
                    self.scan_range::<P, SCAN>(&row, start, end, pad, pass);
                }
            }
        }
        self.pad(pad);
        pass.pairs(self);
    }

    /// Scan the candidates `start..end` of `row`.
    #[inline(always)]
    fn scan_range<P: PairPass, const SCAN: u8>(&mut self, row: &Row, start: usize, end: usize, pad: Pad, pass: &mut P) {
        let mut b = start;
        while b < end {
            if self.n > CAP - L {
                self.pad(pad);
                pass.pairs(self);
                self.n = 0;
            }
            let count = (end - b).min(L);
            match SCAN {
                // SAFETY: only instantiated with SCAN = AVX512 from functions compiled for
                // and dispatched to CPUs with AVX-512; b + count ≤ the particle count.
                #[cfg(target_arch = "x86_64")]
                scan::AVX512 => unsafe { self.scan_avx512(row, b, count) },
                // SAFETY: only instantiated with SCAN = AVX2 from functions compiled for and
                // dispatched to CPUs with AVX2 and POPCNT; b + count ≤ the particle count.
                #[cfg(target_arch = "x86_64")]
                scan::AVX2 => unsafe { self.scan_avx2(row, b, count) },
                _ => self.scan_scalar(row, b, count),
            }
            b += count;
        }
    }

    /// Keep the candidates `b..b + count` (count ≤ L) of one row, one at a time without
    /// branches. The x offset of candidate q is (base − cell[q])·cs, exact.
    #[inline(always)]
    fn scan_scalar(&mut self, r: &Row, b: usize, count: usize) {
        let Row { x: px, y: py, z: pz, cell: cells, base, point: o, ty, tz, cs, support2 } = *r;
        for q in b..b + count {
            let tx = (base as i32 - cells[q] as i32) as f32 * cs;
            let rx = o[0] - (px[q] - tx);
            let ry = o[1] - (py[q] + ty);
            let rz = o[2] - (pz[q] + tz);
            let r2 = rx * rx + ry * ry + rz * rz;
            let n = self.n;
            self.idx[n] = q as u32;
            self.rx[n] = rx;
            self.ry[n] = ry;
            self.rz[n] = rz;
            let keep = r2 < support2;
            self.n = n + keep as usize;
        }
    }

    /// [`Neighbours::scan_scalar`] 16 candidates at once: masked loads, a compare, and
    /// compress-stores of the kept indices and distance vectors.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,popcnt")]
    #[inline]
    unsafe fn scan_avx512(&mut self, r: &Row, b: usize, count: usize) {
        use std::arch::x86_64::*;
        let Row { x: px, y: py, z: pz, cell: cells, base, point: o, ty, tz, cs, support2 } = *r;
        debug_assert!(b + count <= px.len() && count <= L && self.n + L <= CAP + L);
        let live: __mmask16 = if count >= 16 { 0xffff } else { (1u32 << count) as u16 - 1 };
        let x = _mm512_maskz_loadu_ps(live, px.as_ptr().add(b));
        let y = _mm512_maskz_loadu_ps(live, py.as_ptr().add(b));
        let z = _mm512_maskz_loadu_ps(live, pz.as_ptr().add(b));
        let cb = _mm512_maskz_loadu_epi32(live, cells.as_ptr().add(b) as *const i32);
        let q = in_cell_frame_avx512([x, y, z], cb, base, cs, ty, tz);
        let rx = _mm512_sub_ps(_mm512_set1_ps(o[0]), q[0]);
        let ry = _mm512_sub_ps(_mm512_set1_ps(o[1]), q[1]);
        let rz = _mm512_sub_ps(_mm512_set1_ps(o[2]), q[2]);
        let r2 = _mm512_fmadd_ps(rz, rz, _mm512_fmadd_ps(ry, ry, _mm512_mul_ps(rx, rx)));
        let keep = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(live, r2, _mm512_set1_ps(support2));
        let ids = _mm512_add_epi32(_mm512_set1_epi32(b as i32), _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
        self.push_avx512(keep, ids, [rx, ry, rz]);
    }

    /// Append the lanes `keep` of 16 neighbours (indices `ids`, distance vectors `r`) to the
    /// buffer, in lane order. Compress in registers and store whole vectors (a compress straight
    /// to memory is slow on current CPUs); the lanes past the kept ones are scratch, overwritten
    /// next time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,popcnt")]
    #[inline]
    pub(crate) unsafe fn push_avx512(&mut self, keep: std::arch::x86_64::__mmask16, ids: std::arch::x86_64::__m512i, r: [std::arch::x86_64::__m512; 3]) {
        use std::arch::x86_64::*;
        let n = self.n;
        _mm512_storeu_si512(self.idx.as_mut_ptr().add(n) as *mut _, _mm512_maskz_compress_epi32(keep, ids));
        _mm512_storeu_ps(self.rx.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, r[0]));
        _mm512_storeu_ps(self.ry.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, r[1]));
        _mm512_storeu_ps(self.rz.as_mut_ptr().add(n), _mm512_maskz_compress_ps(keep, r[2]));
        self.n = n + keep.count_ones() as usize;
    }

    /// [`Neighbours::scan_scalar`] 8 candidates at a time (two halves of the ≤ 16): loads
    /// ([`load8_avx2`] for a partial half), the same arithmetic in the same order (no FMA, so the
    /// same bits), a compare whose sign mask picks a row of [`PACK8`], and one permute per stream
    /// that moves the kept lanes to the front, in order, before a whole-vector store. A full
    /// batch computes both halves before storing either, so that their work overlaps.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline]
    unsafe fn scan_avx2(&mut self, r: &Row, b: usize, count: usize) {
        use std::arch::x86_64::*;
        debug_assert!(b + count <= r.x.len() && count <= L && self.n + L <= CAP + L);
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let v = Avx2Row {
            point: [_mm256_set1_ps(r.point[0]), _mm256_set1_ps(r.point[1]), _mm256_set1_ps(r.point[2])],
            ty: _mm256_set1_ps(r.ty),
            tz: _mm256_set1_ps(r.tz),
            cs: _mm256_set1_ps(r.cs),
            base: _mm256_set1_epi32(r.base as i32),
            support2: _mm256_set1_ps(r.support2),
        };
        let (px, py, pz, pc) = (r.x.as_ptr(), r.y.as_ptr(), r.z.as_ptr(), r.cell.as_ptr() as *const i32);
        if count == L {
            let lo = v.half(
                _mm256_loadu_ps(px.add(b)),
                _mm256_loadu_ps(py.add(b)),
                _mm256_loadu_ps(pz.add(b)),
                _mm256_loadu_si256(pc.add(b) as *const __m256i),
                0xff,
            );
            let q = b + 8;
            let hi = v.half(
                _mm256_loadu_ps(px.add(q)),
                _mm256_loadu_ps(py.add(q)),
                _mm256_loadu_ps(pz.add(q)),
                _mm256_loadu_si256(pc.add(q) as *const __m256i),
                0xff,
            );
            self.push_avx2(lo, _mm256_add_epi32(_mm256_set1_epi32(b as i32), lanes));
            self.push_avx2(hi, _mm256_add_epi32(_mm256_set1_epi32(q as i32), lanes));
            return;
        }
        let mut done = 0;
        while done < count {
            let m = (count - done).min(8);
            let q = b + done;
            let (x, y, z, cell) = load8_avx2(r.x, r.y, r.z, r.cell, q, m);
            let half = v.half(x, y, z, cell, (1u32 << m) - 1);
            self.push_avx2(half, _mm256_add_epi32(_mm256_set1_epi32(q as i32), lanes));
            done += 8;
        }
    }

    /// Store the kept lanes of eight neighbours (indices `ids`; one half of the AVX2 scan, or a
    /// batch of a group list) at the end of the buffer, in lane order; the lanes past the kept
    /// ones are scratch, overwritten next time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline]
    pub(crate) unsafe fn push_avx2(&mut self, h: Avx2Half, ids: std::arch::x86_64::__m256i) {
        use std::arch::x86_64::*;
        let perm = _mm256_loadu_si256(PACK8[h.keep as usize].as_ptr() as *const __m256i);
        let n = self.n;
        _mm256_storeu_si256(self.idx.as_mut_ptr().add(n) as *mut __m256i, _mm256_permutevar8x32_epi32(ids, perm));
        _mm256_storeu_ps(self.rx.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(h.r[0], perm));
        _mm256_storeu_ps(self.ry.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(h.r[1], perm));
        _mm256_storeu_ps(self.rz.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(h.r[2], perm));
        self.n = n + h.keep.count_ones() as usize;
    }

    #[inline(always)]
    pub(crate) fn pad(&mut self, pad: Pad) {
        let end = self.n.div_ceil(L) * L;
        for k in self.n..end {
            self.idx[k] = pad.index;
            self.rx[k] = pad.r;
            self.ry[k] = 0.0;
            self.rz[k] = 0.0;
        }
    }

    /// Number of lane groups to process (the buffer is padded).
    #[inline(always)]
    pub fn groups(&self) -> usize {
        self.n.div_ceil(L)
    }
}

/// The per-row constants of the AVX2 scan, broadcast.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx2Row {
    point: [std::arch::x86_64::__m256; 3],
    ty: std::arch::x86_64::__m256,
    tz: std::arch::x86_64::__m256,
    cs: std::arch::x86_64::__m256,
    base: std::arch::x86_64::__m256i,
    support2: std::arch::x86_64::__m256,
}

/// Candidates at `p` (m, relative to the corners of their own cells `cell`) placed in the frame
/// of the point's cell: (x − (base − cell)·cs, y + ty, z + tz), with `base` the row's cell at
/// dx = 0 and `ty`, `tz` its offsets (m, see [`Row`]). The point scans and the group scan
/// (`group_scan.rs`) both place candidates with this one function, so that a member's r_ab from
/// the group list has the bits of its own scan's.
///
/// # Safety
/// The CPU must have AVX-512 F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn in_cell_frame_avx512(
    p: [std::arch::x86_64::__m512; 3],
    cell: std::arch::x86_64::__m512i,
    base: u32,
    cs: f32,
    ty: f32,
    tz: f32,
) -> [std::arch::x86_64::__m512; 3] {
    use std::arch::x86_64::*;
    let tx = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_sub_epi32(_mm512_set1_epi32(base as i32), cell)), _mm512_set1_ps(cs));
    [_mm512_sub_ps(p[0], tx), _mm512_add_ps(p[1], _mm512_set1_ps(ty)), _mm512_add_ps(p[2], _mm512_set1_ps(tz))]
}

/// [`in_cell_frame_avx512`] on 8 lanes, the row's constants broadcast.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn in_cell_frame_avx2(
    p: [std::arch::x86_64::__m256; 3],
    cell: std::arch::x86_64::__m256i,
    base: std::arch::x86_64::__m256i,
    cs: std::arch::x86_64::__m256,
    ty: std::arch::x86_64::__m256,
    tz: std::arch::x86_64::__m256,
) -> [std::arch::x86_64::__m256; 3] {
    use std::arch::x86_64::*;
    let tx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_sub_epi32(base, cell)), cs);
    [_mm256_sub_ps(p[0], tx), _mm256_add_ps(p[1], ty), _mm256_add_ps(p[2], tz)]
}

/// The positions and cells of the eight candidates `q..q + 8`, with AVX2: plain loads, or, for a
/// batch that would read past the end of the arrays, masked ones (the lanes from `count` on are
/// zero). Masked loads cost several times a plain load on some CPUs (AMD Zen 1 among them), so
/// only the very end of the arrays takes them; the caller drops the lanes past `count`.
///
/// # Safety
/// `q + count` must not exceed the arrays' length, `count` ≤ 8; the CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn load8_avx2(
    x: &[f32],
    y: &[f32],
    z: &[f32],
    cell: &[u32],
    q: usize,
    count: usize,
) -> (std::arch::x86_64::__m256, std::arch::x86_64::__m256, std::arch::x86_64::__m256, std::arch::x86_64::__m256i) {
    use std::arch::x86_64::*;
    let (px, py, pz, pc) = (x.as_ptr().add(q), y.as_ptr().add(q), z.as_ptr().add(q), cell.as_ptr().add(q) as *const i32);
    if q + 8 <= x.len().min(y.len()).min(z.len()).min(cell.len()) {
        (_mm256_loadu_ps(px), _mm256_loadu_ps(py), _mm256_loadu_ps(pz), _mm256_loadu_si256(pc as *const __m256i))
    } else {
        let live = _mm256_cmpgt_epi32(_mm256_set1_epi32(count as i32), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        (_mm256_maskload_ps(px, live), _mm256_maskload_ps(py, live), _mm256_maskload_ps(pz, live), _mm256_maskload_epi32(pc, live))
    }
}

/// Eight candidates' r_ab and which of them to keep (bit j for lane j).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Avx2Half {
    pub(crate) r: [std::arch::x86_64::__m256; 3],
    pub(crate) keep: u32,
}

#[cfg(target_arch = "x86_64")]
impl Avx2Row {
    /// r = point − (x − (base − cell)·cs, y + ty, z + tz) and r² < (2h)², for the lanes in
    /// `live`: the arithmetic of [`Neighbours::scan_scalar`], operation for operation.
    #[target_feature(enable = "avx2,fma,popcnt")]
    #[inline]
    unsafe fn half(
        &self,
        x: std::arch::x86_64::__m256,
        y: std::arch::x86_64::__m256,
        z: std::arch::x86_64::__m256,
        cell: std::arch::x86_64::__m256i,
        live: u32,
    ) -> Avx2Half {
        use std::arch::x86_64::*;
        let q = in_cell_frame_avx2([x, y, z], cell, self.base, self.cs, self.ty, self.tz);
        let rx = _mm256_sub_ps(self.point[0], q[0]);
        let ry = _mm256_sub_ps(self.point[1], q[1]);
        let rz = _mm256_sub_ps(self.point[2], q[2]);
        let r2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(rx, rx), _mm256_mul_ps(ry, ry)), _mm256_mul_ps(rz, rz));
        let inside = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(r2, self.support2)) as u32;
        Avx2Half { r: [rx, ry, rz], keep: inside & live }
    }
}

/// For each 8-bit keep mask, the source lane of each output lane that puts the kept lanes first,
/// in their order (the rest 0): the left-packing table of the AVX2 scan, 8 KiB.
#[cfg(target_arch = "x86_64")]
pub(crate) static PACK8: [[u32; 8]; 256] = pack8();

#[cfg(target_arch = "x86_64")]
const fn pack8() -> [[u32; 8]; 256] {
    let mut t = [[0u32; 8]; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut k, mut lane) = (0, 0);
        while lane < 8 {
            if (mask >> lane) & 1 == 1 {
                t[mask][k] = lane as u32;
                k += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    t
}

#[cfg(test)]
pub(crate) mod tests {
    //! The row scan keeps exactly the brute-force neighbours, with the right distance vectors,
    //! at every instruction level, for all-particle and fluid-only passes, in 2D and 3D.
    use super::*;
    use crate::particles::ParticleKind;
    use crate::simd::{self, SimdLevel};
    use crate::soa::Soa3;
    use crate::Dim;
    use std::collections::BTreeMap;

    struct Collect<const FLUID: bool> {
        found: BTreeMap<u32, [f32; 3]>,
        /// Every kept entry in buffer order, as bits: scans that must agree bit for bit compare these.
        order: Vec<(u32, [u32; 3])>,
        pad: u32,
    }

    impl<const FLUID: bool> PairPass for Collect<FLUID> {
        const FLUID_ONLY: bool = FLUID;
        fn pairs(&mut self, nb: &Neighbours) {
            for k in 0..nb.groups() * L {
                if nb.idx[k] == self.pad && nb.rx[k] == 0.0 && nb.ry[k] == 0.0 && nb.rz[k] == 0.0 {
                    continue;
                }
                assert!(self.found.insert(nb.idx[k], [nb.rx[k], nb.ry[k], nb.rz[k]]).is_none(), "{} kept twice", nb.idx[k]);
                self.order.push((nb.idx[k], [nb.rx[k].to_bits(), nb.ry[k].to_bits(), nb.rz[k].to_bits()]));
            }
        }
    }

    fn rng(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// What a scan gave: the pairs checked against brute force, and every kept entry (index, the
    /// bits of r) in buffer order.
    type Scanned = (usize, Vec<(u32, [u32; 3])>);

    /// The pairs checked against brute force, and every kept entry in buffer order.
    fn run<const FLUID: bool, const SCAN: u8>(g: &CellGrid, pos: &Soa3<f64>, kind: &[ParticleKind], support: f64) -> Scanned {
        let mut nb = Neighbours::new();
        let mut checked = 0;
        let mut order = Vec::new();
        // Every neighbour (from = 0), and only those of higher index (from = a + 1: the pairs a
        // owns in the interaction pass).
        for (a, upper) in (0..pos.len()).step_by(5).flat_map(|a| [(a, false), (a, true)]) {
            let mut pass = Collect::<FLUID> { found: BTreeMap::new(), order: Vec::new(), pad: a as u32 };
            let from = if upper { a + 1 } else { 0 };
            nb.gather::<_, SCAN>(g, g.posc.get(a), g.cell[a], (support * support) as f32, from, Pad { index: a as u32, r: 0.0 }, &mut pass);
            let x = pos.get(a);
            for b in 0..pos.len() {
                let y = pos.get(b);
                let r = [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
                let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                let wanted = b != a && (!FLUID || kind[b] == ParticleKind::Fluid) && (!upper || b > a);
                match pass.found.get(&(b as u32)) {
                    Some(rk) => {
                        assert!(wanted && d < support * (1.0 + 1e-6), "{b} kept for {a} at {d} m (support {support})");
                        for i in 0..3 {
                            assert!((rk[i] as f64 - r[i]).abs() < 1e-8, "r_ab of {a}, {b}: {rk:?} vs {r:?}");
                        }
                        checked += 1;
                    }
                    None => assert!(!wanted || d > support * (1.0 - 1e-6), "{b} missed for {a} at {d} m (support {support})"),
                }
            }
            order.append(&mut pass.order);
        }
        (checked, order)
    }

    /// `n` random particles in a 0.3 × 0.15 × 0.12 m box, a quarter of them on a cell border
    /// along x (and with `z_borders` an eighth along z), boundary particles in clusters so that
    /// some cells are all fluid and some mixed; sorted into a grid of cells of
    /// `support / cells_per_support`. Returns the grid, the sorted positions and kinds.
    pub(crate) fn random_grid(
        dim: Dim,
        cells_per_support: f64,
        n: usize,
        support: f64,
        seed: u64,
        z_borders: bool,
    ) -> (CellGrid, Soa3<f64>, Vec<ParticleKind>) {
        let cs = support / cells_per_support;
        let (min, max) = ([5.0, -0.05, 0.0], [5.3, 0.1, 0.12]);
        let mut state = seed;
        let mut pos = Soa3::default();
        let mut kind = Vec::new();
        for i in 0..n {
            let mut p = [0.0; 3];
            for a in 0..3 {
                p[a] = min[a] + rng(&mut state) * (max[a] - min[a]);
            }
            if i % 4 == 0 {
                p[0] = min[0] + (rng(&mut state) * 0.3 / cs).floor() * cs;
            }
            if z_borders && i % 8 == 1 {
                p[2] = min[2] + (rng(&mut state) * 0.12 / cs).floor() * cs;
            }
            if dim == Dim::Two {
                p[1] = 0.0;
            }
            pos.push(p);
            kind.push(if p[2] < 0.03 || i % 7 == 0 { ParticleKind::Boundary } else { ParticleKind::Fluid });
        }
        let mut g = CellGrid::new(dim, min, max, cs, support);
        let (perm, _) = g.sort(&pos, &kind, &vec![0; pos.len()]);
        let perm = perm.to_vec();
        let mut sorted = Soa3::default();
        let sorted_kind: Vec<ParticleKind> = perm.iter().map(|&i| kind[i as usize]).collect();
        for &i in &perm {
            sorted.push(pos.get(i as usize));
        }
        g.finish(&mut Vec::new());
        (g, sorted, sorted_kind)
    }

    fn check(dim: Dim, cells_per_support: f64) {
        let support = 0.026;
        let (g, sorted, sorted_kind) = random_grid(dim, cells_per_support, 2500, support, 0x9e3779b97f4a7c15u64 ^ cells_per_support.to_bits(), false);
        let all = run::<false, { scan::SCALAR }>(&g, &sorted, &sorted_kind, support);
        let fluid = run::<true, { scan::SCALAR }>(&g, &sorted, &sorted_kind, support);
        let (n0, n1) = (all.0, fluid.0);
        assert!(n0 > 7500 && n1 > 3000, "too few pairs checked: {n0}, {n1}");
        #[cfg(target_arch = "x86_64")]
        if simd::level() >= SimdLevel::Avx2 {
            // SAFETY: the CPU has AVX2 and POPCNT (detected).
            #[target_feature(enable = "avx2,fma,popcnt")]
            unsafe fn both(g: &CellGrid, s: &Soa3<f64>, k: &[ParticleKind], support: f64) -> [Scanned; 2] {
                [run::<false, { scan::AVX2 }>(g, s, k, support), run::<true, { scan::AVX2 }>(g, s, k, support)]
            }
            let [a2, f2] = unsafe { both(&g, &sorted, &sorted_kind, support) };
            // The same neighbours, in the same order, with the same bits.
            assert!(a2 == all, "AVX2 scan differs from the scalar scan (all particles)");
            assert!(f2 == fluid, "AVX2 scan differs from the scalar scan (fluid only)");
        }
        #[cfg(target_arch = "x86_64")]
        if simd::level() == SimdLevel::Avx512 {
            // SAFETY: the CPU has AVX-512 (detected).
            #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
            unsafe fn both(g: &CellGrid, s: &Soa3<f64>, k: &[ParticleKind], support: f64) -> (usize, usize) {
                (run::<false, { scan::AVX512 }>(g, s, k, support).0, run::<true, { scan::AVX512 }>(g, s, k, support).0)
            }
            assert_eq!(unsafe { both(&g, &sorted, &sorted_kind, support) }, (n0, n1));
        }
    }

    #[test]
    fn row_scan_keeps_exactly_the_neighbours_3d() {
        check(Dim::Three, 2.0);
        check(Dim::Three, 1.0);
    }

    #[test]
    fn row_scan_keeps_exactly_the_neighbours_2d() {
        check(Dim::Two, 2.0);
        check(Dim::Two, 1.0);
    }
}
