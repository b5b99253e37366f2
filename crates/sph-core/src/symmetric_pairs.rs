//! The interaction pass with each pair computed once, for both particles (the pass of
//! `interaction.rs`, the same pair terms, another summation order; chosen by
//! [`PairScheme::Symmetric`](crate::interaction::PairScheme)).
//!
//! The lower index of a fluid pair, or the particle a fluid particle meets first, owns the pair
//! (a pair with no fluid particle has no terms). A particle's neighbours of higher index lie in
//! its own cell and the cells after it, so its scan reads half the rows of a full gather. Its own
//! terms are summed in lanes; its neighbours' are scattered. The particles are cut into a fixed
//! number of chunks (not one per thread) that run in parallel, each adding into its own window —
//! its particles and those after it as far as one cell row and plane on — and the windows are then
//! summed in chunk order, so the result does not depend on the thread count. It differs from the
//! gather pass's only by rounding (`tests/simd_parity.rs`).

use crate::boundary::code;
use crate::interaction::{lane_max, lane_sum, visc, DiffusionKind, InteractionInput, LaminarConstants, Lanes, PairConstants, Rates, NO_LAMINAR};
use crate::neighbours::CellGrid;
use crate::pair_buffer::{scan, Neighbours, Pad, PairPass, L};
use crate::simd::SimdLevel;
use crate::soa::Soa3;
use crate::terms::density_diffusion::{fourtakas_pair, molteni_pair};
use crate::terms::{continuity, momentum, sps, viscosity};
use rayon::prelude::*;
use std::ops::Range;

/// How the pass splits the particles: a fixed number of chunks (not one per thread), so that the
/// order of every sum, and so the result, does not depend on the thread count.
const CHUNKS: usize = 32;
/// Fewest particles in a chunk.
const MIN_CHUNK: usize = 256;
/// Particles per block of the final reduction.
const BLOCK: usize = 512;

/// One particle's partial sums in a [`Window`]: acceleration (3, m/s²), Σ V_b v_ab·∇_aW_ab (1/s),
/// the density-diffusion pair terms before δ·2h·c0, the largest viscous time-step term (1/s), and
/// 1 where a DBC wall neighbour was seen (0 otherwise); the eighth entry pads the record to 32
/// bytes, so that a scatter touches one record.
type Record = [f32; 8];
const R_AX: usize = 0;
const R_CONT: usize = 3;
const R_DDT: usize = 4;
const R_VISC: usize = 5;
const R_DBC: usize = 6;

/// What one chunk's pairs add to the particles they reach: the chunk's own particles and those
/// after it up to the last cell a pair can reach (`start..start + sums.len()`, sorted order).
#[derive(Clone, Debug, Default)]
pub(crate) struct Window {
    start: usize,
    sums: Vec<Record>,
}

impl Window {
    fn reset(&mut self, start: usize, len: usize) {
        self.start = start;
        self.sums.clear();
        self.sums.resize(len, [0.0; 8]);
    }

    /// Add one pair's terms (or one particle's lane sums) to particle `b`.
    #[inline(always)]
    fn add(&mut self, b: usize, acc: [f32; 3], cont: f32, ddt: f32, visc: f32, near_dbc: f32) {
        debug_assert!(b >= self.start && b - self.start < self.sums.len());
        // SAFETY: b is the particle that owns the pair or its partner of higher index, which lies
        // at most one cell row and plane past the chunk: inside the window (`partition`).
        let s = unsafe { self.sums.get_unchecked_mut(b - self.start) };
        s[R_AX] += acc[0];
        s[R_AX + 1] += acc[1];
        s[R_AX + 2] += acc[2];
        s[R_CONT] += cont;
        s[R_DDT] += ddt;
        s[R_VISC] = s[R_VISC].max(visc);
        s[R_DBC] = s[R_DBC].max(near_dbc);
    }
}

/// The pass's reusable work arrays: chunk bounds, the end of each chunk's window, the windows.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairScratch {
    bounds: Vec<usize>,
    ends: Vec<usize>,
    windows: Vec<Window>,
}

impl PairScratch {
    pub(crate) fn memory_bytes(&self) -> usize {
        8 * (self.bounds.capacity() + self.ends.capacity()) + self.windows.iter().map(|w| 32 * w.sums.capacity()).sum::<usize>()
    }

    /// Split `0..n` into chunks of equal size and find how far each chunk's pairs reach: a pair
    /// (a, b) with b > a has b in a cell at most `reach` cells further along each axis, so at
    /// most reach·(1 + nx + nx·ny) cells after a's.
    fn partition(&mut self, g: &CellGrid, n: usize) {
        let s = &g.shape;
        let nx = s.dims[0] as usize;
        let off = s.reach as usize * (1 + nx + nx * s.dims[1] as usize);
        let last_cell = s.cell_count() - 1;
        let size = n.div_ceil(CHUNKS).max(MIN_CHUNK);
        self.bounds.clear();
        self.ends.clear();
        let mut a = 0;
        while a < n {
            let e = (a + size).min(n);
            let top = (g.cell[e - 1] as usize + off).min(last_cell);
            self.bounds.push(a);
            self.ends.push((g.cell_start[2 * top + 2] as usize).clamp(e, n));
            a = e;
        }
        self.bounds.push(n);
    }
}

/// Run the pass over all particles into `out` at instruction level `level` (already checked
/// against the CPU by [`interaction::compute_at`](crate::interaction::compute_at)).
pub(crate) fn compute_at(level: SimdLevel, c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    match (c.laminar.is_some(), c.diffusion) {
        (false, DiffusionKind::None) => run::<0, { visc::ARTIFICIAL }>(level, c, inp, out),
        (false, DiffusionKind::Molteni) => run::<1, { visc::ARTIFICIAL }>(level, c, inp, out),
        (false, DiffusionKind::Fourtakas) => run::<2, { visc::ARTIFICIAL }>(level, c, inp, out),
        (true, DiffusionKind::None) => run::<0, { visc::LAMINAR_SPS }>(level, c, inp, out),
        (true, DiffusionKind::Molteni) => run::<1, { visc::LAMINAR_SPS }>(level, c, inp, out),
        (true, DiffusionKind::Fourtakas) => run::<2, { visc::LAMINAR_SPS }>(level, c, inp, out),
    }
}

fn run<const DDT: u8, const VISC: u8>(level: SimdLevel, c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    let n = inp.rho.len();
    if n == 0 {
        return;
    }
    let Rates { ace, arc, visc_dt, scratch } = out;
    scratch.partition(inp.grid, n);
    let chunks = scratch.bounds.len() - 1;
    scratch.windows.resize_with(chunks, Window::default);
    let (bounds, ends) = (&scratch.bounds, &scratch.ends);
    scratch.windows.par_iter_mut().enumerate().with_max_len(1).for_each(|(k, w)| {
        w.reset(bounds[k], ends[k] - bounds[k]);
        let range = bounds[k]..bounds[k + 1];
        match level {
            // SAFETY: `level` only names instruction sets `simd::level()` detected on this CPU.
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => unsafe { chunk_avx512::<DDT, VISC>(c, inp, range, w) },
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => unsafe { chunk_avx2::<DDT, VISC>(c, inp, range, w) },
            _ => chunk_generic::<DDT, VISC, { scan::SCALAR }>(c, inp, range, w),
        }
    });
    reduce(c, inp, scratch, ace, arc, visc_dt);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
unsafe fn chunk_avx512<const DDT: u8, const VISC: u8>(c: &PairConstants, inp: &InteractionInput, range: Range<usize>, w: &mut Window) {
    chunk_generic::<DDT, VISC, { scan::AVX512 }>(c, inp, range, w)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn chunk_avx2<const DDT: u8, const VISC: u8>(c: &PairConstants, inp: &InteractionInput, range: Range<usize>, w: &mut Window) {
    chunk_generic::<DDT, VISC, { scan::AVX2 }>(c, inp, range, w)
}

/// Every pair a particle of `range` owns: a fluid particle owns its pairs with the particles after
/// it (any kind), a wall or floating particle its pairs with the fluid particles after it.
/// Switched-off mDBC particles own none (the fluid ignores them).
#[inline(always)]
fn chunk_generic<const DDT: u8, const VISC: u8, const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, range: Range<usize>, w: &mut Window) {
    let mut nb = Neighbours::new();
    let lam = c.laminar.unwrap_or(NO_LAMINAR);
    for a in range {
        let wc = inp.fields.wall_code[a];
        let pad = Pad { index: a as u32, r: 0.0 };
        let (grid, point, cell, support2) = (inp.grid, inp.grid.posc.get(a), inp.grid.cell[a], c.kernel.support2);
        let side = Sides::splat::<VISC>(inp, a);
        if wc == code::FLUID {
            let mut pass = OwnedPairs::<DDT, VISC, true> { c, lam: &lam, inp, a: side, s: Lanes::zero(), w: &mut *w };
            nb.gather::<_, SCAN>(grid, point, cell, support2, a + 1, pad, &mut pass);
            let s = &pass.s;
            let acc = [lane_sum(&s.ax), lane_sum(&s.ay), lane_sum(&s.az)];
            w.add(a, acc, lane_sum(&s.cont), lane_sum(&s.ddt), lane_max(&s.visc), lane_max(&s.bound));
        } else if wc != code::OFF && grid.fluid_in_reach(a) {
            // (A wall or floating particle with no fluid within reach owns no pair.)
            let mut pass = OwnedPairs::<DDT, VISC, false> { c, lam: &lam, inp, a: side, s: Lanes::zero(), w: &mut *w };
            nb.gather::<_, SCAN>(grid, point, cell, support2, a + 1, pad, &mut pass);
            let s = &pass.s;
            let acc = [lane_sum(&s.ax), lane_sum(&s.ay), lane_sum(&s.az)];
            w.add(a, acc, lane_sum(&s.cont), 0.0, lane_max(&s.visc), 0.0);
        }
    }
}

/// Sum the windows into the rates, in chunk order (so the same bits on any number of threads),
/// and turn the sums into each kind's rates: a fluid particle's dρ/dt is ρ_a·Σ + D_a (no D_a
/// next to a DBC wall, as in DualSPHysics); a DBC wall particle's ρ_a·Σ over its fluid
/// neighbours (Crespo et al. 2007) and no acceleration; a floating particle's acceleration and
/// ρ_a·Σ; an mDBC wall particle's nothing (the mDBC pass sets its density, `boundary/mdbc.rs`).
fn reduce(c: &PairConstants, inp: &InteractionInput, sc: &PairScratch, ace: &mut Soa3<f32>, arc: &mut [f32], visc_dt: &mut [f32]) {
    let chunks = sc.windows.len();
    let (ax, ay, az) = ace.split_mut();
    ax.par_chunks_mut(BLOCK)
        .zip(ay.par_chunks_mut(BLOCK))
        .zip(az.par_chunks_mut(BLOCK))
        .zip(arc.par_chunks_mut(BLOCK))
        .zip(visc_dt.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(blk, ((((ax, ay), az), arc), vdt))| {
            let t0 = blk * BLOCK;
            let len = ax.len();
            let mut sum = [[0.0f32; 8]; BLOCK];
            // The windows that reach this block: those ending after t0 and starting before its end.
            let first = sc.ends[..chunks].partition_point(|&e| e <= t0);
            let last = sc.bounds[..chunks].partition_point(|&s| s < t0 + len);
            for w in &sc.windows[first..last] {
                let lo = t0.max(w.start);
                let hi = (t0 + len).min(w.start + w.sums.len());
                for t in lo..hi {
                    let (s, add) = (&mut sum[t - t0], &w.sums[t - w.start]);
                    for q in 0..R_VISC {
                        s[q] += add[q];
                    }
                    s[R_VISC] = s[R_VISC].max(add[R_VISC]);
                    s[R_DBC] = s[R_DBC].max(add[R_DBC]);
                }
            }
            for (i, s) in sum[..len].iter().enumerate() {
                let a = t0 + i;
                let (rho, wc) = (inp.rho[a], inp.fields.wall_code[a]);
                let (acc, rate, visc) = if wc == code::FLUID {
                    let diffusion = if s[R_DBC] > 0.0 { 0.0 } else { c.ddt_coef * s[R_DDT] };
                    ([s[R_AX], s[R_AX + 1], s[R_AX + 2]], rho * s[R_CONT] + diffusion, s[R_VISC])
                } else if wc == code::DBC {
                    ([0.0; 3], rho * s[R_CONT], s[R_VISC])
                } else if wc == code::FLOAT_DBC || wc == code::FLOAT_MDBC {
                    ([s[R_AX], s[R_AX + 1], s[R_AX + 2]], rho * s[R_CONT], s[R_VISC])
                } else {
                    ([0.0; 3], 0.0, 0.0)
                };
                (ax[i], ay[i], az[i], arc[i], vdt[i]) = (acc[0], acc[1], acc[2], rate, visc);
            }
        });
}

/// `$body` once for each lane j = 0..16, written out, so that the compiler sees straight-line
/// code per lane (the loads of one field into the 16 lanes become one vector, built in registers).
macro_rules! each_lane {
    ($j:ident, $body:block) => {{
        const _: () = assert!(L == 16);
        {
            let $j: usize = 0;
            $body
        }
        {
            let $j: usize = 1;
            $body
        }
        {
            let $j: usize = 2;
            $body
        }
        {
            let $j: usize = 3;
            $body
        }
        {
            let $j: usize = 4;
            $body
        }
        {
            let $j: usize = 5;
            $body
        }
        {
            let $j: usize = 6;
            $body
        }
        {
            let $j: usize = 7;
            $body
        }
        {
            let $j: usize = 8;
            $body
        }
        {
            let $j: usize = 9;
            $body
        }
        {
            let $j: usize = 10;
            $body
        }
        {
            let $j: usize = 11;
            $body
        }
        {
            let $j: usize = 12;
            $body
        }
        {
            let $j: usize = 13;
            $body
        }
        {
            let $j: usize = 14;
            $body
        }
        {
            let $j: usize = 15;
            $body
        }
    }};
}

/// One value per lane.
type V = [f32; L];

/// What the pair terms read of the particles on one side of L pairs, lane by lane.
#[derive(Clone, Copy)]
struct Sides {
    /// Velocity, m/s.
    v: [V; 3],
    /// Density, kg/m³.
    rho: V,
    /// P/ρ, m²/s².
    pr: V,
    /// 1/ρ, m³/kg.
    inv_rho: V,
    /// τ/ρ² (laminar + SPS only; zero otherwise and for all but fluid particles).
    tau: [V; 6],
    /// `boundary::code`.
    wc: V,
}

impl Sides {
    /// One particle in every lane.
    #[inline(always)]
    fn splat<const VISC: u8>(inp: &InteractionInput, a: usize) -> Sides {
        let tau = if VISC == visc::LAMINAR_SPS { inp.tau[a] } else { [0.0; 6] };
        Sides {
            v: [[inp.vel.x[a]; L], [inp.vel.y[a]; L], [inp.vel.z[a]; L]],
            rho: [inp.rho[a]; L],
            pr: [inp.fields.p_over_rho[a]; L],
            inv_rho: [inp.fields.inv_rho[a]; L],
            tau: tau.map(|t| [t; L]),
            wc: [inp.fields.wall_code[a]; L],
        }
    }

    /// The neighbours of buffer group `grp`.
    #[inline(always)]
    fn load<const VISC: u8>(inp: &InteractionInput, nb: &Neighbours, grp: usize) -> Sides {
        let fl = inp.fields;
        let mut s = Sides { v: [[0.0; L]; 3], rho: [0.0; L], pr: [0.0; L], inv_rho: [0.0; L], tau: [[0.0; L]; 6], wc: [0.0; L] };
        each_lane!(j, {
            // SAFETY: grp·L + j < CAP + L, and every index in the buffer is a particle of this
            // stage (below 2³¹: the offsets are i32 so that the loads take 32-bit indices);
            // `tau` has one entry per particle under laminar + SPS (asserted by `compute_at`).
            unsafe {
                let b = *nb.idx.get_unchecked(grp * L + j) as i32 as isize;
                s.v[0][j] = *inp.vel.x.as_ptr().offset(b);
                s.v[1][j] = *inp.vel.y.as_ptr().offset(b);
                s.v[2][j] = *inp.vel.z.as_ptr().offset(b);
                s.rho[j] = *inp.rho.as_ptr().offset(b);
                s.pr[j] = *fl.p_over_rho.as_ptr().offset(b);
                s.inv_rho[j] = *fl.inv_rho.as_ptr().offset(b);
                s.wc[j] = *fl.wall_code.as_ptr().offset(b);
                if VISC == visc::LAMINAR_SPS {
                    let t = *inp.tau.as_ptr().offset(b);
                    for q in 0..6 {
                        s.tau[q][j] = t[q];
                    }
                }
            }
        });
        s
    }
}

/// The terms of L pairs between fluid particles f and neighbours o, lane by lane.
#[derive(Clone, Copy)]
struct PairTerms {
    /// dv_f/dt on o's account, m/s²; o's own is −acc (every particle has the same mass).
    acc: [V; 3],
    /// f's continuity term V_o v_fo·∇_fW_fo and o's V_f v_of·∇_oW_of (1/s).
    cont_f: V,
    cont_o: V,
    /// f's density-diffusion term and o's (before δ·2h·c0; o's is only used when o is fluid).
    ddt_f: V,
    ddt_o: V,
    /// The viscous time-step term, the same for both, 1/s.
    visc: V,
    /// 1 when o is a DBC wall particle (it turns f's diffusion off), else 0.
    dbc: V,
}

/// Every pair term between fluid particles `f` and their neighbours `o` (o's `boundary::code`:
/// fluid, an mDBC or DBC wall (α·boundary factor), an mDBC wall switched off (ignored), or a
/// floating body (α as fluid, no diffusion)), with r = x_f − x_o (m), for both particles at once:
/// the momentum terms are antisymmetric (`terms/momentum.rs`, `terms/viscosity.rs`,
/// `terms/sps.rs`), the continuity and diffusion terms are computed from each side
/// (`terms/continuity.rs`, `terms/density_diffusion.rs`). Written as short loops over the lanes,
/// each of which the compiler turns into vector instructions.
#[inline(always)]
fn fluid_pairs<const DDT: u8, const VISC: u8>(c: &PairConstants, lam: &LaminarConstants, f: &Sides, o: &Sides, r: &[V; 3]) -> PairTerms {
    let m = c.mass;
    let mut t = PairTerms { acc: [[0.0; L]; 3], cont_f: [0.0; L], cont_o: [0.0; L], ddt_f: [0.0; L], ddt_o: [0.0; L], visc: [0.0; L], dbc: [0.0; L] };
    let (mut is_b, mut fk, mut r2, mut dv_r, mut inv_r2e) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    for j in 0..L {
        let wc = o.wc[j];
        is_b[j] = code::wall(wc);
        let on = code::visible(wc);
        t.dbc[j] = code::dbc(wc);
        let (rx, ry, rz) = (r[0][j], r[1][j], r[2][j]);
        r2[j] = rx * rx + ry * ry + rz * rz;
        fk[j] = on * c.kernel.grad_factor(r2[j].sqrt());
        dv_r[j] = (f.v[0][j] - o.v[0][j]) * rx + (f.v[1][j] - o.v[1][j]) * ry + (f.v[2][j] - o.v[2][j]) * rz;
        inv_r2e[j] = 1.0 / (r2[j] + c.eta2);
        t.visc[j] = on * viscosity::dt_term(dv_r[j], inv_r2e[j]);
        t.cont_f[j] = continuity::pair(m * o.inv_rho[j], fk[j], dv_r[j]);
        t.cont_o[j] = continuity::pair(m * f.inv_rho[j], fk[j], dv_r[j]);
    }
    if VISC == visc::ARTIFICIAL {
        for j in 0..L {
            let pf = momentum::pressure_factor(m, f.pr[j], o.pr[j], f.inv_rho[j], o.inv_rho[j]);
            let alpha = c.alpha_c0_h + is_b[j] * (c.alpha_c0_h_bound - c.alpha_c0_h);
            let w = -(pf + viscosity::monaghan_factor(alpha, m, dv_r[j], inv_r2e[j], f.rho[j], o.rho[j])) * fk[j];
            for a in 0..3 {
                t.acc[a][j] = w * r[a][j];
            }
        }
    } else {
        for j in 0..L {
            let pf = momentum::pressure_factor(m, f.pr[j], o.pr[j], f.inv_rho[j], o.inv_rho[j]);
            let tau: [f32; 6] = std::array::from_fn(|q| f.tau[q][j] + o.tau[q][j]);
            let nu4 = lam.nu4 + is_b[j] * (lam.nu4_bound - lam.nu4);
            let rj = [r[0][j], r[1][j], r[2][j]];
            let dv = [f.v[0][j] - o.v[0][j], f.v[1][j] - o.v[1][j], f.v[2][j] - o.v[2][j]];
            let v = sps::pair_acceleration(nu4, m, fk[j], rj, r2[j], inv_r2e[j], f.rho[j], o.rho[j], dv, tau);
            let w = -pf * fk[j];
            for a in 0..3 {
                t.acc[a][j] = w * rj[a] + v[a];
            }
        }
    }
    // Diffusion into f from fluid and mDBC wall neighbours: DualSPHysics skips floating ones, and
    // turns it off next to DBC (fk is 0 for a switched-off one).
    if DDT == 1 {
        for j in 0..L {
            let diffusing = code::diffusing(o.wc[j]);
            let x = fk[j] * r2[j] * inv_r2e[j];
            t.ddt_f[j] = diffusing * molteni_pair(f.rho[j], o.inv_rho[j], m, x);
            t.ddt_o[j] = molteni_pair(o.rho[j], f.inv_rho[j], m, x);
        }
    } else if DDT == 2 {
        let h = &c.hydrostatic;
        for j in 0..L {
            let diffusing = code::diffusing(o.wc[j]);
            let x = fk[j] * r2[j] * inv_r2e[j];
            let gz = -(c.gravity[0] * r[0][j] + c.gravity[1] * r[1][j] + c.gravity[2] * r[2][j]);
            t.ddt_f[j] = diffusing * fourtakas_pair(f.rho[j], o.rho[j], h.rho_h(gz), m * o.inv_rho[j], x);
            t.ddt_o[j] = fourtakas_pair(o.rho[j], f.rho[j], h.rho_h(-gz), m * f.inv_rho[j], x);
        }
    }
    t
}

/// The distance vectors of buffer group `grp`, r_ab, or r_ba = −r_ab with `NEG`.
#[inline(always)]
fn distances<const NEG: bool>(nb: &Neighbours, grp: usize) -> [V; 3] {
    let k = grp * L;
    let mut r = [[0.0; L]; 3];
    r[0].copy_from_slice(&nb.rx[k..k + L]);
    r[1].copy_from_slice(&nb.ry[k..k + L]);
    r[2].copy_from_slice(&nb.rz[k..k + L]);
    if NEG {
        for v in r.iter_mut().flatten() {
            *v = -*v;
        }
    }
    r
}

/// One particle's pairs with the particles after it, their terms summed in lanes for it and
/// scattered to the window for its neighbours. `FLUID`: a fluid particle, whose pairs are with
/// every particle after it. Otherwise a wall or floating particle, whose pairs are with the fluid
/// particles after it and whose own terms are the exact reaction of what the fluid feels from it,
/// continuity and the time-step term (contacts with walls and other bodies are the body
/// dynamics' business, not SPH's; DualSPHysics with an external solver does the same).
struct OwnedPairs<'a, 'b, const DDT: u8, const VISC: u8, const FLUID: bool> {
    c: &'a PairConstants,
    lam: &'a LaminarConstants,
    inp: &'a InteractionInput<'b>,
    a: Sides,
    s: Lanes,
    w: &'a mut Window,
}

impl<const DDT: u8, const VISC: u8, const FLUID: bool> PairPass for OwnedPairs<'_, '_, DDT, VISC, FLUID> {
    const FLUID_ONLY: bool = !FLUID;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        let (c, lam, inp) = (self.c, self.lam, self.inp);
        let (s, w) = (&mut self.s, &mut *self.w);
        for grp in 0..nb.groups() {
            let b = Sides::load::<VISC>(inp, nb, grp);
            if FLUID {
                // This particle is each pair's f, its neighbours the pairs' o.
                let t = fluid_pairs::<DDT, VISC>(c, lam, &self.a, &b, &distances::<false>(nb, grp));
                for j in 0..L {
                    s.ax[j] += t.acc[0][j];
                    s.ay[j] += t.acc[1][j];
                    s.az[j] += t.acc[2][j];
                    s.cont[j] += t.cont_f[j];
                    s.ddt[j] += t.ddt_f[j];
                    s.visc[j] = s.visc[j].max(t.visc[j]);
                    s.bound[j] = s.bound[j].max(t.dbc[j]);
                }
                // The neighbours' side (a padding entry, a's own index, adds zeros).
                for j in 0..L {
                    let acc = [-t.acc[0][j], -t.acc[1][j], -t.acc[2][j]];
                    w.add(nb.idx[grp * L + j] as usize, acc, t.cont_o[j], t.ddt_o[j], t.visc[j], 0.0);
                }
            } else {
                // The fluid neighbours are the pairs' f, this particle their o.
                let t = fluid_pairs::<DDT, VISC>(c, lam, &b, &self.a, &distances::<true>(nb, grp));
                for j in 0..L {
                    s.ax[j] -= t.acc[0][j];
                    s.ay[j] -= t.acc[1][j];
                    s.az[j] -= t.acc[2][j];
                    s.cont[j] += t.cont_o[j];
                    s.visc[j] = s.visc[j].max(t.visc[j]);
                }
                // The fluid's side (a padding entry, this particle's own index, adds zeros and a
                // DBC flag that its kind ignores).
                for j in 0..L {
                    let acc = [t.acc[0][j], t.acc[1][j], t.acc[2][j]];
                    w.add(nb.idx[grp * L + j] as usize, acc, t.cont_f[j], t.ddt_f[j], t.visc[j], t.dbc[j]);
                }
            }
        }
    }
}
