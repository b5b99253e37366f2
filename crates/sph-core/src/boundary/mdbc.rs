//! Modified dynamic boundary condition, mDBC (English, Domínguez, Vacondio, Crespo, Stansby,
//! Lind, Chiapponi & Gómez-Gesteira 2021, Comp. Part. Mech. 9:1; PHYSICS.md, "Walls").
//!
//! Every stage, before the interaction: each mDBC boundary particle b looks at its ghost node
//! x_g = x_b + g (the mirror of b through the wall surface, `geometry::WallVectors`, rotated with
//! its object) and gathers the fluid particles f within 2h of it. With r = x_g − x_f, the
//! first-order corrected interpolation (English et al. 2021, eqs. 7–9) is the linear system
//!
//! ```text
//! [ Σ V W      −Σ V W rᵀ    ] [ρ_g ]   [Σ m W ]
//! [ Σ V ∇W     −Σ V ∇W ⊗ rᵀ ] [∇ρ  ] = [Σ m ∇W]
//! ```
//!
//! (4×4 in 3D, 3×3 in 2D), V = m/ρ_f, ∇W = F(r)·r. Then, per mode:
//!
//! - `Vel0` (v1): ρ_b = ρ_g + ∇ρ·(x_b − x_g) when |det A| ≥ 10⁻³; the Shepard value
//!   Σ m W / Σ V W when the system is ill-conditioned; ρ0 when no fluid is near. The wall shows
//!   the fluid its own velocity.
//! - `NoSlip`, `FreeSlip` (v2, DualSPHysics 5.4 "mDBC2"): ρ_g first-order when Σ V W ≥ 0.1,
//!   |det A| ≥ 10⁻³ and the scaled condition number dp²·‖A‖∞‖A⁻¹‖∞ ≤ 50, else
//!   max(ρ0, Shepard); then the hydrostatic pressure correction from ghost to particle,
//!   P_b = P(ρ_g) + ρ0 ((g − a_wall)·n)((x_b − x_g)·n), ρ_b = ρ(P_b) by the Tait law (DualSPHysics
//!   uses the linearised law here); the wall velocity shown to the fluid is 2v_wall − v_g (no-slip)
//!   or v_g with its normal component mirrored about the wall's (free-slip), v_g the Shepard mean
//!   at the ghost. A particle whose ghost sees no fluid is switched off: the fluid ignores it.
//!
//! The result is clamped to [ρ0, rho_max]: like a DBC wall (Crespo et al. 2007), an mDBC wall
//! never pulls the fluid in — suction at a wall sucked splashing particles through it in the
//! SPHERIC Test 10 sloshing tank — and a ghost that sees a few splashing particles can
//! extrapolate far out of range. DualSPHysics' v1 leaves the first-order value unclamped. mDBC
//! particles do not evolve their density by continuity (the interaction skips them), and density
//! diffusion stays on next to them.

use super::motion::Pose;
use super::{BoundaryCondition, RestFrame, Slip};
use crate::eos::Tait;
use crate::group_scan::{with_group_candidates, GroupCandidates};
use crate::interaction::CandidateScan;
use crate::kernel::Wendland;
use crate::neighbours::CellGrid;
use crate::pair_buffer::{scan, with_neighbours, Neighbours, Pad, PairPass, L};
use crate::params::{Dim, Params};
use crate::particles::Particles;
use crate::simd::SimdLevel;
use crate::soa::Soa3;
use rayon::prelude::*;

/// |det A| below this: the system is ill-conditioned (DualSPHysics `DeterminantLimit`).
pub const DET_LIMIT: f64 = 1e-3;
/// dp²·‖A‖∞‖A⁻¹‖∞ above this: ill-conditioned (v2).
pub const COND_LIMIT: f64 = 50.0;
/// Σ V W below this: too little fluid for a first-order estimate (v2).
pub const SHEPARD_LIMIT: f64 = 0.1;

/// Constants of the pass.
#[derive(Clone, Copy, Debug)]
pub struct MdbcConstants {
    pub kernel: Wendland,
    /// The extrapolated density is kept in [ρ0, rho_max], kg/m³: a wall never pulls the fluid
    /// in (as DBC's clamp, Crespo et al. 2007), and a ghost that sees a few splashing particles
    /// can extrapolate far out of range.
    pub rho_range: (f32, f32),
    pub mass: f32,
    pub rho0: f64,
    pub gravity: [f64; 3],
    pub eos: Tait,
    pub dim: Dim,
    pub dp: f64,
}

impl MdbcConstants {
    pub fn new(p: &Params) -> Self {
        MdbcConstants {
            kernel: Wendland::new(p.h, p.dim),
            rho_range: (p.rho0 as f32, p.settings.rho_max as f32),
            mass: p.mass as f32,
            rho0: p.rho0,
            gravity: p.gravity,
            eos: Tait::new(p.rho0, p.c0, p.gamma),
            dim: p.dim,
            dp: p.dp,
        }
    }
}

/// What the pass reads.
pub struct MdbcInput<'a> {
    pub grid: &'a CellGrid,
    pub particles: &'a Particles,
    pub rest: &'a RestFrame,
    /// Boundary condition of each object.
    pub conditions: &'a [BoundaryCondition],
    /// Pose of each object now.
    pub poses: &'a [Pose],
}

/// The pass's result for every particle (sorted order); only mDBC boundary particles are set.
#[derive(Clone, Debug, Default)]
pub struct MdbcResult {
    /// Density, kg/m³.
    pub rho: Vec<f32>,
    /// Velocity the wall shows the fluid, m/s.
    pub vel: Soa3<f32>,
    /// 1 when the ghost sees fluid (or in v1 mode), 0 when switched off.
    pub on: Vec<u8>,
    /// 1 when the first-order estimate was used.
    pub first_order: Vec<u8>,
    /// Work array: each particle's volume m/ρ, m³ ([`GhostInput`]).
    vol: Vec<f32>,
}

impl MdbcResult {
    pub fn memory_bytes(&self) -> usize {
        4 * (self.rho.capacity() + 3 * self.vel.x.capacity() + self.vol.capacity()) + self.on.capacity() + self.first_order.capacity()
    }

    /// Follow the particles through a grid rebuild's reordering (a stage that keeps the last
    /// pass's result instead of running one).
    pub(crate) fn permute(&mut self, r: &crate::reorder::Reorder, s: &mut crate::reorder::PermuteScratch) {
        r.apply(&mut self.rho, &mut s.f32s);
        r.apply_soa3(&mut self.vel, &mut s.f32s);
        r.apply(&mut self.on, &mut s.u8s);
        r.apply(&mut self.first_order, &mut s.u8s);
    }
}

const CHUNK: usize = 64;

/// Run the pass: every mDBC boundary particle's density, wall velocity and on/off state. With
/// `scan` grouped (AVX-512 or AVX2), ghost nodes in one cell share one candidate scan
/// (`group_scan.rs`), the same bits as their own scans. (Whole cells: a wall's ghost nodes lie on
/// planes, and groups by quarter of a cell, as the fluid's in the interaction, ran slower on
/// CaseDambreak's mDBC walls, AVX-512 and AVX2 alike: BENCHMARKS.md, stop 37.)
pub fn compute(level: SimdLevel, scan: CandidateScan, c: &MdbcConstants, inp: &MdbcInput, out: &mut MdbcResult) {
    let n = inp.particles.len();
    out.rho.resize(n, 0.0);
    out.vel.resize(n, [0.0; 3]);
    out.on.resize(n, 0);
    out.first_order.resize(n, 0);
    out.vol.resize(n, 0.0);
    let mass = c.mass;
    out.vol.par_iter_mut().zip(&inp.particles.rho).with_min_len(4096).for_each(|(v, &rho)| *v = mass / rho);
    let inp = &GhostInput { input: inp, vol: &out.vol };
    let (vx, vy, vz) = out.vel.split_mut();
    out.rho
        .par_chunks_mut(CHUNK)
        .zip(vx.par_chunks_mut(CHUNK))
        .zip(vy.par_chunks_mut(CHUNK))
        .zip(vz.par_chunks_mut(CHUNK))
        .zip(out.on.par_chunks_mut(CHUNK))
        .zip(out.first_order.par_chunks_mut(CHUNK))
        .enumerate()
        .with_max_len(1)
        .for_each(|(chunk, (((((rho, vx), vy), vz), on), fo))| {
            let mut o = ChunkOut { rho, vx, vy, vz, on, fo };
            with_neighbours(|nb| {
                with_waiting(|todo| {
                    // With the grouped scan, the ghost nodes inside the grid wait in `todo` and are
                    // summed by group after the loop.
                    let grouped = level >= SimdLevel::Avx2 && scan == CandidateScan::Grouped;
                    for k in 0..o.rho.len() {
                        let b = chunk * CHUNK + k;
                        let p = inp.particles;
                        if !p.kind[b].is_solid() {
                            continue;
                        }
                        let BoundaryCondition::Mdbc(slip) = inp.conditions[p.object[b] as usize] else {
                            continue;
                        };
                        // Only particles that fluid can reach matter: none of the cells around b holding
                        // fluid, no fluid particle is within 2h of it. Such a particle rests at ρ0 (and
                        // v2 switches it off).
                        if !inp.grid.fluid_in_reach(b) {
                            let w = inp.poses[p.object[b] as usize].velocity_at(p.pos.get(b));
                            let rest = Resolved { rho: c.rho0 as f32, vel: w.map(|v| v as f32), on: slip == Slip::Vel0, first_order: false };
                            o.put(k, c, &rest);
                            continue;
                        }
                        if grouped {
                            let g = locate(inp, b);
                            let cs = inp.grid.shape.cell_size as f32;
                            if g.point.iter().all(|&v| (0.0..=cs).contains(&v)) {
                                todo.push(Waiting { key: g.cell, k: k as u32, node: g, slip });
                                continue;
                            }
                        }
                        let sums = match level {
                            // SAFETY: `level` only names instruction sets detected on this CPU.
                            #[cfg(target_arch = "x86_64")]
                            SimdLevel::Avx512 => unsafe { ghost_sums_avx512(c, inp, b, slip, nb) },
                            #[cfg(target_arch = "x86_64")]
                            SimdLevel::Avx2 => unsafe { ghost_sums_avx2(c, inp, b, slip, nb) },
                            _ => ghost_sums::<{ scan::SCALAR }>(c, inp, b, slip, nb),
                        };
                        o.put(k, c, &resolve(c, slip, &sums));
                    }
                    #[cfg(target_arch = "x86_64")]
                    if !todo.is_empty() {
                        todo.sort_unstable_by_key(|t| (t.key, t.k));
                        let mut store = |k: usize, slip: Slip, sums: &GhostSums| o.put(k, c, &resolve(c, slip, sums));
                        with_group_candidates(|gc| {
                            let mut i = 0;
                            while i < todo.len() {
                                let j = i + todo[i..].iter().take_while(|t| t.key == todo[i].key).count();
                                let group = &todo[i..j];
                                // SAFETY: `level` (AVX-512 or AVX2 when `grouped`) was detected on this CPU.
                                unsafe {
                                    if level == SimdLevel::Avx512 {
                                        ghost_group_avx512(c, inp, chunk * CHUNK, group, nb, gc, &mut store)
                                    } else {
                                        ghost_group_avx2(c, inp, chunk * CHUNK, group, nb, gc, &mut store)
                                    }
                                };
                                i = j;
                            }
                        });
                    }
                })
            })
        });
}

thread_local! {
    /// Each thread's list of ghost nodes waiting for their group, reused by every task (a list
    /// made per task of 128 particles was 10 KB zeroed for each, ~1 % of an mDBC run).
    static WAITING: std::cell::RefCell<Vec<Waiting>> = std::cell::RefCell::new(Vec::with_capacity(CHUNK));
}

/// Run `f` with this thread's (emptied) list of waiting ghost nodes; not re-entrant.
fn with_waiting<R>(f: impl FnOnce(&mut Vec<Waiting>) -> R) -> R {
    WAITING.with(|w| {
        let mut todo = w.borrow_mut();
        todo.clear();
        f(&mut todo)
    })
}

/// What the ghost sums read: the pass's input and each particle's volume m/ρ (m³), computed once
/// per pass (the same f32 quotient a division per pair gives).
struct GhostInput<'a, 'b> {
    input: &'a MdbcInput<'b>,
    vol: &'a [f32],
}

impl<'b> std::ops::Deref for GhostInput<'_, 'b> {
    type Target = MdbcInput<'b>;
    fn deref(&self) -> &MdbcInput<'b> {
        self.input
    }
}

/// One task's slice of the pass's results.
struct ChunkOut<'a> {
    rho: &'a mut [f32],
    vx: &'a mut [f32],
    vy: &'a mut [f32],
    vz: &'a mut [f32],
    on: &'a mut [u8],
    fo: &'a mut [u8],
}

impl ChunkOut<'_> {
    /// Particle k's result, the density kept in [ρ0, rho_max].
    #[inline(always)]
    fn put(&mut self, k: usize, c: &MdbcConstants, r: &Resolved) {
        self.rho[k] = r.rho.clamp(c.rho_range.0, c.rho_range.1);
        (self.vx[k], self.vy[k], self.vz[k]) = (r.vel[0], r.vel[1], r.vel[2]);
        self.on[k] = r.on as u8;
        self.fo[k] = r.first_order as u8;
    }
}

/// A boundary particle whose ghost node waits for its group: the node's cell, the
/// particle's index in the chunk, the node as [`locate`] found it, the wall mode.
#[derive(Clone, Copy)]
struct Waiting {
    key: u32,
    k: u32,
    node: Ghost,
    slip: Slip,
}

/// The ghost sums of one group of boundary particles whose ghost nodes lie in one cell, from
/// one shared scan ([`GroupCandidates`]), each handed to `store` with the
/// member's index in the chunk and wall mode. Each member's neighbours, and so its sums, are
/// those of its own scan bit for bit. A lone member, a group whose list overflows and a member
/// with more than `CAP − L` neighbours scan for themselves.
///
/// # Safety
/// The CPU must have the instructions `SCAN` names (AVX-512 F, VL, DQ, BW; or AVX2), FMA and
/// POPCNT.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn ghost_group<const SCAN: u8>(
    c: &MdbcConstants,
    inp: &GhostInput,
    base: usize,
    members: &[Waiting],
    nb: &mut Neighbours,
    gc: &mut GroupCandidates,
    store: &mut impl FnMut(usize, Slip, &GhostSums),
) {
    let cell = members[0].key;
    let shared = members.len() >= 2 && {
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for t in members {
            for a in 0..3 {
                lo[a] = lo[a].min(t.node.point[a]);
                hi[a] = hi[a].max(t.node.point[a]);
            }
        }
        gc.scan_box::<true, SCAN>(inp.grid, lo, hi, cell, c.kernel.support2)
    };
    for t in members {
        let b = base + t.k as usize;
        let sums = if shared && gc.keep_within::<SCAN>(t.node.point, c.kernel.support2, nb) {
            nb.pad(ghost_pad(c));
            if t.slip == Slip::Vel0 {
                ghost_pass::<false, SCAN>(c, inp, b, &t.node, |p| p.pairs(nb))
            } else {
                ghost_pass::<true, SCAN>(c, inp, b, &t.node, |p| p.pairs(nb))
            }
        } else {
            ghost_sums::<SCAN>(c, inp, b, t.slip, nb)
        };
        store(t.k as usize, t.slip, &sums);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
unsafe fn ghost_group_avx512(
    c: &MdbcConstants,
    inp: &GhostInput,
    base: usize,
    members: &[Waiting],
    nb: &mut Neighbours,
    gc: &mut GroupCandidates,
    store: &mut impl FnMut(usize, Slip, &GhostSums),
) {
    ghost_group::<{ scan::AVX512 }>(c, inp, base, members, nb, gc, store)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn ghost_group_avx2(
    c: &MdbcConstants,
    inp: &GhostInput,
    base: usize,
    members: &[Waiting],
    nb: &mut Neighbours,
    gc: &mut GroupCandidates,
    store: &mut impl FnMut(usize, Slip, &GhostSums),
) {
    ghost_group::<{ scan::AVX2 }>(c, inp, base, members, nb, gc, store)
}

/// Sums over the fluid around a ghost node.
#[derive(Clone, Copy, Debug, Default)]
struct GhostSums {
    /// Σ m W, Σ m ∇W (x, y, z).
    b: [f64; 4],
    /// The matrix A, row-major.
    a: [[f64; 4]; 4],
    /// Σ V W v (v2 modes only; 0 in `Vel0`).
    vel: [f64; 3],
    /// Ghost − particle, m.
    ghost: [f64; 3],
    normal: [f64; 3],
    /// Wall velocity and acceleration at the particle, m/s, m/s².
    wall_vel: [f64; 3],
    wall_acc: [f64; 3],
}

/// Per-lane partial sums, 20 of them: Σ m W, Σ m F r (3), Σ V W, Σ V W r (3), Σ V F r (3),
/// Σ V F r ⊗ r (6, symmetric), Σ V W v (3). A is assembled from them.
struct Lanes {
    s: [[f32; L]; 20],
}

/// The pair pass at a ghost node. With `VEL` false (mode `Vel0`), the velocity sums Σ V W v are
/// left out: v1 never reads them, and they cost three of the four reads per neighbour.
struct GhostPass<'a, 'b, const VEL: bool> {
    c: &'a MdbcConstants,
    inp: &'a MdbcInput<'b>,
    /// m/ρ of each particle, m³.
    vol: &'a [f32],
    lanes: Lanes,
}

/// Run `f` on a fresh pass (see [`GhostPass`] for `VEL`) and finish the sums of node `g` of
/// boundary particle `b`.
#[inline(always)]
fn ghost_pass<const VEL: bool, const SCAN: u8>(
    c: &MdbcConstants,
    inp: &GhostInput,
    b: usize,
    g: &Ghost,
    f: impl FnOnce(&mut GhostPass<'_, '_, VEL>),
) -> GhostSums {
    let mut pass = GhostPass::<VEL> { c, inp: inp.input, vol: inp.vol, lanes: Lanes { s: [[0.0; L]; 20] } };
    f(&mut pass);
    ghost_finish::<VEL, SCAN>(&pass.lanes, inp, b, g)
}

impl<const VEL: bool> PairPass for GhostPass<'_, '_, VEL> {
    const FLUID_ONLY: bool = true;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        let (c, inp) = (self.c, self.inp);
        let v = &inp.particles.vel;
        let vols = self.vol;
        let s = &mut self.lanes.s;
        for grp in 0..nb.groups() {
            for j in 0..L {
                let k = grp * L + j;
                // SAFETY: k < CAP + L; every index in the buffer is a particle of this stage
                // (below 2³¹).
                let (f, rx, ry, rz) =
                    unsafe { (*nb.idx.get_unchecked(k) as i32 as isize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k)) };
                // SAFETY: f is a particle of this stage.
                let vol = unsafe { *vols.as_ptr().offset(f) };
                let r = (rx * rx + ry * ry + rz * rz).sqrt();
                let (w, fr) = c.kernel.w_and_grad_factor(r);
                let (vw, vf) = (vol * w, vol * fr);
                let mf = c.mass * fr;
                let (gx, gy, gz) = (vf * rx, vf * ry, vf * rz);
                s[0][j] += c.mass * w;
                s[1][j] += mf * rx;
                s[2][j] += mf * ry;
                s[3][j] += mf * rz;
                s[4][j] += vw;
                s[5][j] += vw * rx;
                s[6][j] += vw * ry;
                s[7][j] += vw * rz;
                s[8][j] += gx;
                s[9][j] += gy;
                s[10][j] += gz;
                s[11][j] += gx * rx;
                s[12][j] += gx * ry;
                s[13][j] += gx * rz;
                s[14][j] += gy * ry;
                s[15][j] += gy * rz;
                s[16][j] += gz * rz;
                if VEL {
                    // SAFETY: as above.
                    let (vfx, vfy, vfz) = unsafe { (*v.x.as_ptr().offset(f), *v.y.as_ptr().offset(f), *v.z.as_ptr().offset(f)) };
                    s[17][j] += vw * vfx;
                    s[18][j] += vw * vfy;
                    s[19][j] += vw * vfz;
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
unsafe fn ghost_sums_avx512(c: &MdbcConstants, inp: &GhostInput, b: usize, slip: Slip, nb: &mut Neighbours) -> GhostSums {
    ghost_sums::<{ scan::AVX512 }>(c, inp, b, slip, nb)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn ghost_sums_avx2(c: &MdbcConstants, inp: &GhostInput, b: usize, slip: Slip, nb: &mut Neighbours) -> GhostSums {
    ghost_sums::<{ scan::AVX2 }>(c, inp, b, slip, nb)
}

/// Where boundary particle `b`'s ghost node is.
#[derive(Clone, Copy)]
struct Ghost {
    /// Ghost − particle, m.
    ghost: [f64; 3],
    normal: [f64; 3],
    /// The cell that holds the node (clamped to the grid), and the node relative to its
    /// corner, m.
    cell: u32,
    point: [f32; 3],
}

#[inline(always)]
fn locate(inp: &MdbcInput, b: usize) -> Ghost {
    let p = inp.particles;
    let pose = &inp.poses[p.object[b] as usize];
    let id = p.id[b] as usize;
    let ghost = pose.rotate(inp.rest.ghost.get(id).map(|v| v as f64));
    let normal = pose.rotate(inp.rest.normal.get(id).map(|v| v as f64));
    let x = p.pos.get(b);
    let xg = [x[0] + ghost[0], x[1] + ghost[1], x[2] + ghost[2]];
    let shape = &inp.grid.shape;
    let cg = shape.coords_of(xg);
    let corner = shape.corner(cg);
    let point = [(xg[0] - corner[0]) as f32, (xg[1] - corner[1]) as f32, (xg[2] - corner[2]) as f32];
    Ghost { ghost, normal, cell: shape.index(cg), point }
}

/// Padding: any index, at a distance beyond the support (every term is then 0).
#[inline(always)]
fn ghost_pad(c: &MdbcConstants) -> Pad {
    Pad { index: 0, r: 2.5 * c.kernel.h }
}

/// Locate the ghost node of boundary particle `b` and sum over the fluid around it.
#[inline(always)]
fn ghost_sums<const SCAN: u8>(c: &MdbcConstants, inp: &GhostInput, b: usize, slip: Slip, nb: &mut Neighbours) -> GhostSums {
    let g = locate(inp, b);
    let (grid, support2, pad) = (inp.grid, c.kernel.support2, ghost_pad(c));
    if slip == Slip::Vel0 {
        ghost_pass::<false, SCAN>(c, inp, b, &g, |p| nb.gather::<_, SCAN>(grid, g.point, g.cell, support2, 0, pad, p))
    } else {
        ghost_pass::<true, SCAN>(c, inp, b, &g, |p| nb.gather::<_, SCAN>(grid, g.point, g.cell, support2, 0, pad, p))
    }
}

/// The ghost sums from the pass over the node's fluid neighbours (with `VEL`, those of
/// [`GhostPass`], the velocity sums too).
#[inline(always)]
fn ghost_finish<const VEL: bool, const SCAN: u8>(lanes: &Lanes, inp: &MdbcInput, b: usize, g: &Ghost) -> GhostSums {
    let pose = &inp.poses[inp.particles.object[b] as usize];
    let x = inp.particles.pos.get(b);
    // Each sum in f64 ([`lane_sum`]); without `VEL`, the last three are not summed.
    let used = if VEL { 20 } else { 17 };
    let mut t = [0.0f64; 20];
    for (ti, si) in t[..used].iter_mut().zip(&lanes.s) {
        #[cfg(target_arch = "x86_64")]
        if SCAN == scan::AVX512 {
            // SAFETY: the pass runs at level AVX512 only on a CPU with AVX-512 F (`compute`).
            *ti = unsafe { lane_sum_avx512(si) };
            continue;
        }
        *ti = lane_sum(si);
    }
    let sum = |i: usize| t[i];
    let mut out = GhostSums { ghost: g.ghost, normal: g.normal, ..Default::default() };
    out.b = [sum(0), sum(1), sum(2), sum(3)];
    // A = [[Σ V W, −Σ V W rᵀ], [Σ V ∇W, −Σ V ∇W ⊗ rᵀ]], ∇W = F r.
    let (vw_r, vf_r) = ([sum(5), sum(6), sum(7)], [sum(8), sum(9), sum(10)]);
    let rr = [[sum(11), sum(12), sum(13)], [sum(12), sum(14), sum(15)], [sum(13), sum(15), sum(16)]];
    out.a[0][0] = sum(4);
    for i in 0..3 {
        out.a[0][i + 1] = -vw_r[i];
        out.a[i + 1][0] = vf_r[i];
        for j in 0..3 {
            out.a[i + 1][j + 1] = -rr[i][j];
        }
    }
    if VEL {
        out.vel = [sum(17), sum(18), sum(19)];
    }
    out.wall_vel = pose.velocity_at(x);
    out.wall_acc = pose.acceleration_at(x);
    out
}

/// The f64 sum of one sum's sixteen lanes, as a tree over lane pairs: ((p0 + p1) + (p2 + p3)) +
/// ((p4 + p5) + (p6 + p7)), p_k the lanes 2k and 2k + 1 side by side, then the two sides. An f64
/// sum of sixteen f32 values is exact, whatever the order, unless their magnitudes span more than
/// 2²⁵ (24-bit significands, 4 bits of carry, 53 bits), so the order rarely shows. Written with
/// SSE2 (part of x86-64): the compiler vectorises a plain loop across the sums instead, one
/// load per lane.
#[inline(always)]
fn lane_sum(s: &[f32; L]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_add_pd, _mm_cvtps_pd, _mm_cvtsd_f64, _mm_loadu_ps, _mm_movehl_ps, _mm_unpackhi_pd};
        // SAFETY: SSE2 is part of x86-64; the loads read s[4q .. 4q + 4] for q < 4.
        unsafe {
            let quad = |q: usize| {
                let x = _mm_loadu_ps(s.as_ptr().add(4 * q));
                (_mm_cvtps_pd(x), _mm_cvtps_pd(_mm_movehl_ps(x, x)))
            };
            let ((p0, p1), (p2, p3), (p4, p5), (p6, p7)) = (quad(0), quad(1), quad(2), quad(3));
            let v = _mm_add_pd(_mm_add_pd(_mm_add_pd(p0, p1), _mm_add_pd(p2, p3)), _mm_add_pd(_mm_add_pd(p4, p5), _mm_add_pd(p6, p7)));
            _mm_cvtsd_f64(v) + _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let p = |k: usize| [s[2 * k] as f64, s[2 * k + 1] as f64];
        let add = |a: [f64; 2], b: [f64; 2]| [a[0] + b[0], a[1] + b[1]];
        let v = add(add(add(p(0), p(1)), add(p(2), p(3))), add(add(p(4), p(5)), add(p(6), p(7))));
        v[0] + v[1]
    }
}

/// [`lane_sum`] on whole AVX-512 vectors: the same lane pairs added in the same tree (an f64
/// addition's operands commute exactly), so the same bits, in about half the instructions.
///
/// # Safety
/// The CPU must have AVX-512 F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn lane_sum_avx512(s: &[f32; L]) -> f64 {
    use std::arch::x86_64::*;
    // p0 | p1 | p2 | p3 and p4 | p5 | p6 | p7, each p_k two f64 of 128 bits.
    let lo = _mm512_cvtps_pd(_mm256_loadu_ps(s.as_ptr()));
    let hi = _mm512_cvtps_pd(_mm256_loadu_ps(s.as_ptr().add(8)));
    // Each 128-bit chunk plus its neighbour: (p0 + p1) twice, (p2 + p3) twice; likewise hi.
    const SWAP: i32 = 0b10_11_00_01;
    let lo = _mm512_add_pd(lo, _mm512_shuffle_f64x2::<SWAP>(lo, lo));
    let hi = _mm512_add_pd(hi, _mm512_shuffle_f64x2::<SWAP>(hi, hi));
    // (p0 + p1) | (p2 + p3) | (p4 + p5) | (p6 + p7), then the neighbours' sums again.
    let q = _mm512_shuffle_f64x2::<0b10_00_10_00>(lo, hi);
    let q = _mm512_add_pd(q, _mm512_shuffle_f64x2::<SWAP>(q, q));
    let v = _mm_add_pd(_mm512_castpd512_pd128(q), _mm256_castpd256_pd128(_mm512_extractf64x4_pd::<1>(q)));
    _mm_cvtsd_f64(v) + _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))
}

/// The pass's decision for one particle.
struct Resolved {
    rho: f32,
    vel: [f32; 3],
    on: bool,
    first_order: bool,
}

fn resolve(c: &MdbcConstants, slip: Slip, s: &GhostSums) -> Resolved {
    let vw = s.a[0][0];
    let wall = s.wall_vel.map(|v| v as f32);
    let no_normal = s.normal == [0.0; 3];
    if vw <= 0.0 || no_normal {
        // No fluid near the ghost: rest density; v2 switches the particle off.
        return Resolved { rho: c.rho0 as f32, vel: wall, on: slip == Slip::Vel0 && !no_normal, first_order: false };
    }
    let shepard = s.b[0] / vw;
    // The 3×3 (x, z) system in 2D, the 4×4 one in 3D.
    let (xz, xyz) = ([0, 1, 3], [0, 1, 2, 3]);
    let to_particle = s.ghost.map(|g| -g);
    match slip {
        Slip::Vel0 => {
            let solved = if c.dim == Dim::Two { solve_rhs(&s.a, &s.b, xz) } else { solve_rhs(&s.a, &s.b, xyz) };
            let (rho, first) = match solved {
                Some((u, det)) if det.abs() >= DET_LIMIT => {
                    let grad = [u[1], u[2], u[3]];
                    (u[0] + grad[0] * to_particle[0] + grad[1] * to_particle[1] + grad[2] * to_particle[2], true)
                }
                _ => (shepard, false),
            };
            Resolved { rho: rho as f32, vel: wall, on: true, first_order: first }
        }
        Slip::NoSlip | Slip::FreeSlip => {
            let solved = if c.dim == Dim::Two { solve(&s.a, &s.b, xz) } else { solve(&s.a, &s.b, xyz) };
            let (rho_g, first) = match solved {
                Some((u, det, cond)) if vw >= SHEPARD_LIMIT && det.abs() >= DET_LIMIT && cond * c.dp * c.dp <= COND_LIMIT => (u[0], true),
                _ => (shepard.max(c.rho0), false),
            };
            let n = s.normal;
            let force_n: f64 = (0..3).map(|k| (c.gravity[k] - s.wall_acc[k]) * n[k]).sum();
            let dist_n: f64 = (0..3).map(|k| to_particle[k] * n[k]).sum();
            let p_b = c.eos.pressure(rho_g as f32) as f64 + c.rho0 * force_n * dist_n;
            let rho = c.eos.density(p_b);
            let vg = s.vel.map(|v| v / vw);
            let vel = match slip {
                Slip::NoSlip => [0, 1, 2].map(|k| 2.0 * s.wall_vel[k] - vg[k]),
                _ => {
                    let dn: f64 = (0..3).map(|k| (s.wall_vel[k] - vg[k]) * n[k]).sum();
                    [0, 1, 2].map(|k| vg[k] + 2.0 * dn * n[k])
                }
            };
            Resolved { rho: rho as f32, vel: vel.map(|v| v as f32), on: true, first_order: first }
        }
    }
}

/// Solve the sub-system of `a u = b` on the rows and columns `idx` by Gauss–Jordan elimination
/// with partial pivoting. Returns u (in the full 4-vector layout, unused entries 0), det and
/// ‖A‖∞·‖A⁻¹‖∞; `None` when singular. `N`, the size, is a constant so that the loops unroll.
fn solve<const N: usize>(a: &[[f64; 4]; 4], b: &[f64; 4], idx: [usize; N]) -> Option<([f64; 4], f64, f64)> {
    let n = N;
    // [A | I]: the elimination leaves A⁻¹ on the right.
    let mut m = [[0.0f64; 8]; 4];
    for (i, &ri) in idx.iter().enumerate() {
        for (j, &cj) in idx.iter().enumerate() {
            m[i][j] = a[ri][cj];
        }
        m[i][n + i] = 1.0;
    }
    let norm_a = (0..n).map(|i| (0..n).map(|j| m[i][j].abs()).sum::<f64>()).fold(0.0, f64::max);
    let det = eliminate::<N>(&mut m, 2 * n)?;
    let norm_inv = (0..n).map(|i| (0..n).map(|j| m[i][n + j].abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut u = [0.0; 4];
    for (i, &ri) in idx.iter().enumerate() {
        u[ri] = (0..n).map(|j| m[i][n + j] * b[idx[j]]).sum();
    }
    Some((u, det, norm_a * norm_inv))
}

/// As [`solve`], u and det only (no inverse, no condition number): the elimination carries b
/// instead of the identity, under half the row operations in 3D. For mode `Vel0`, which reads
/// neither.
fn solve_rhs<const N: usize>(a: &[[f64; 4]; 4], b: &[f64; 4], idx: [usize; N]) -> Option<([f64; 4], f64)> {
    let n = N;
    // [A | b]: the elimination leaves u on the right.
    let mut m = [[0.0f64; 8]; 4];
    for (i, &ri) in idx.iter().enumerate() {
        for (j, &cj) in idx.iter().enumerate() {
            m[i][j] = a[ri][cj];
        }
        m[i][n] = b[ri];
    }
    let det = eliminate::<N>(&mut m, n + 1)?;
    let mut u = [0.0; 4];
    for (i, &ri) in idx.iter().enumerate() {
        u[ri] = m[i][n];
    }
    Some((u, det))
}

/// Gauss–Jordan elimination with partial pivoting of the N × N left block of `m`, the row
/// operations carried over its first `width` columns; returns det, `None` when singular.
#[inline(always)]
fn eliminate<const N: usize>(m: &mut [[f64; 8]; 4], width: usize) -> Option<f64> {
    let n = N;
    let mut det = 1.0;
    for col in 0..n {
        let piv = (col..n).max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))?;
        if m[piv][col] == 0.0 {
            return None;
        }
        if piv != col {
            m.swap(piv, col);
            det = -det;
        }
        let d = m[col][col];
        det *= d;
        // Columns up to `col` of the left block are never read again (they would become the
        // identity's), so the row operations start after it.
        for j in col + 1..width {
            m[col][j] /= d;
        }
        for row in 0..n {
            if row != col {
                let f = m[row][col];
                if f != 0.0 {
                    for j in col + 1..width {
                        m[row][j] -= f * m[col][j];
                    }
                }
            }
        }
    }
    Some(det)
}

#[cfg(test)]
mod tests {
    use super::{solve, solve_rhs};

    /// The AVX-512 lane sum gives `lane_sum`'s bits, on sums whose lanes span many magnitudes
    /// and signs (where the order of the additions would show).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_vector_lane_sum_is_the_tree_s_bits() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            eprintln!("no AVX-512 F on this CPU: nothing to compare");
            return;
        }
        let mut seed = 987654321u64;
        let mut rand = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut differ_from_plain = 0;
        for _ in 0..20_000 {
            let s: [f32; super::L] = std::array::from_fn(|_| ((rand() * 2.0 - 1.0) * 10f64.powf(rand() * 30.0 - 15.0)) as f32);
            let tree = super::lane_sum(&s);
            // SAFETY: AVX-512 F detected above.
            let vector = unsafe { super::lane_sum_avx512(&s) };
            assert_eq!(tree.to_bits(), vector.to_bits(), "lanes {s:?}");
            differ_from_plain += (s.iter().fold(0.0f64, |a, &x| a + x as f64) != tree) as usize;
        }
        // The inputs are such that the order matters: a sum in lane order differs somewhere.
        assert!(differ_from_plain > 0);
    }

    /// Determinant by cofactor expansion along the first row (n ≤ 4).
    fn det(m: &[Vec<f64>]) -> f64 {
        if m.len() == 1 {
            return m[0][0];
        }
        (0..m.len()).map(|j| if j % 2 == 0 { 1.0 } else { -1.0 } * m[0][j] * det(&minor(m, 0, j))).sum()
    }

    fn minor(m: &[Vec<f64>], r: usize, c: usize) -> Vec<Vec<f64>> {
        m.iter().enumerate().filter(|&(i, _)| i != r).map(|(_, row)| row.iter().enumerate().filter(|&(j, _)| j != c).map(|(_, &v)| v).collect()).collect()
    }

    fn norm_inf(m: &[Vec<f64>]) -> f64 {
        m.iter().map(|row| row.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
    }

    /// u, det and ‖A‖∞‖A⁻¹‖∞ against cofactor expansion and the adjugate, on the 4×4 system and
    /// the 2D 3×3 sub-system, for random matrices, some with zeros where the elimination would
    /// pivot (A[0][0] = 0, a zero column below the diagonal); a singular system gives `None`.
    #[test]
    fn solve_matches_cofactors() {
        let mut seed = 12345u64;
        let mut rand = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for case in 0..400 {
            let mut a = [[0.0; 4]; 4];
            for row in a.iter_mut() {
                for v in row.iter_mut() {
                    *v = rand();
                }
            }
            if case % 4 == 1 {
                a[0][0] = 0.0;
            }
            if case % 4 == 2 {
                a[1][1] = 0.0;
                a[2][1] = 0.0;
                a[3][1] = 0.0;
            }
            let b = [rand(), rand(), rand(), rand()];
            for idx in [vec![0, 1, 2, 3], vec![0, 1, 3]] {
                let got = if idx.len() == 4 { solve(&a, &b, [0, 1, 2, 3]) } else { solve(&a, &b, [0, 1, 3]) };
                let sub: Vec<Vec<f64>> = idx.iter().map(|&r| idx.iter().map(|&c| a[r][c]).collect()).collect();
                let d = det(&sub);
                let (u, det_got, cond) = got.expect("a regular system");
                assert!((det_got - d).abs() <= 1e-12 * (1.0 + d.abs()), "case {case}: det {det_got} against {d}");
                // A u = b on the sub-system; unused entries 0.
                for (i, &r) in idx.iter().enumerate() {
                    let lhs: f64 = idx.iter().enumerate().map(|(j, &c)| sub[i][j] * u[c]).sum();
                    let scale = 1.0 + norm_inf(&sub) * u.iter().map(|v| v.abs()).fold(0.0, f64::max);
                    assert!((lhs - b[r]).abs() <= 1e-9 * scale, "case {case}: row {r} gives {lhs} against {}", b[r]);
                }
                if idx.len() == 3 {
                    assert_eq!(u[2], 0.0);
                }
                // A⁻¹ = adj(A)/det.
                let n = idx.len();
                let inv: Vec<Vec<f64>> =
                    (0..n).map(|i| (0..n).map(|j| if (i + j) % 2 == 0 { 1.0 } else { -1.0 } * det(&minor(&sub, j, i)) / d).collect()).collect();
                let want = norm_inf(&sub) * norm_inf(&inv);
                assert!((cond - want).abs() <= 1e-8 * want, "case {case}: condition {cond} against {want}");
                // Without the inverse: the same det (the same elimination) and u to rounding.
                let (u2, det2) = if n == 4 { solve_rhs(&a, &b, [0, 1, 2, 3]) } else { solve_rhs(&a, &b, [0, 1, 3]) }.expect("a regular system");
                assert_eq!(det2.to_bits(), det_got.to_bits(), "case {case}: det");
                let umax = u.iter().map(|v| v.abs()).fold(0.0, f64::max);
                for k in 0..4 {
                    assert!((u2[k] - u[k]).abs() <= 1e-12 * cond * (1.0 + umax), "case {case}: u[{k}] {} against {}", u2[k], u[k]);
                }
            }
        }
        let mut singular = [[1.0; 4]; 4];
        singular[0][0] = 2.0;
        for row in singular.iter_mut() {
            row[2] = 0.0;
        }
        assert!(solve(&singular, &[1.0; 4], [0, 1, 2, 3]).is_none());
        assert!(solve_rhs(&singular, &[1.0; 4], [0, 1, 2, 3]).is_none());
    }
}
