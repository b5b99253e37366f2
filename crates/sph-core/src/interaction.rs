//! The fused interaction pass: for each particle, for each neighbour within 2h, the pair terms of
//! `terms/` — continuity, density diffusion, pressure, viscosity (artificial, or laminar + SPS
//! with the stresses of `sps_stress.rs`) — and the viscous time-step term, in one loop over the
//! neighbour cells.
//!
//! Each particle gathers its own sums (no writes to neighbours), so the pass runs in parallel over
//! particles without synchronisation and its result does not depend on the thread count. (The
//! same pass with each pair computed once, for both particles: `symmetric_pairs.rs`, chosen by
//! [`PairScheme`].)
//!
//! Per particle, the loop runs in two phases: a branch-free sweep over the candidates of the
//! neighbour cells keeps those within 2h in a small buffer (index and distance vector), then the
//! pair terms run over the kept neighbours only, 16 at a time in independent lanes so that the
//! compiler turns them into vector instructions (see `simd.rs` for the run-time dispatch); each
//! group of 16 reads its neighbours' fields from their rows (`neighbour_rows.rs`: 16 loads and a
//! transpose on AVX2/AVX-512). About one candidate in six is a neighbour (a sphere of radius 2h in a 6h
//! cube). The lanes are summed in a fixed order, so results are deterministic. With AVX-512 or
//! AVX2 the fluid particles of one quarter of a cell share the sweep, each then keeping its own neighbours
//! from the group's short list, the same buffer bit for bit ([`CandidateScan`], `group_scan.rs`).
//!
//! Fluid particles sum over every neighbour but switched-off mDBC particles. DBC boundary
//! particles sum continuity over fluid neighbours only (Crespo et al. 2007) and get no
//! acceleration; mDBC particles are skipped (the mDBC pass sets their density, `boundary/mdbc.rs`).

use crate::boundary::{code, BoundaryCondition};
use crate::eos::Tait;
use crate::group_scan::{with_group_candidates, GroupCandidates};
use crate::kernel::Wendland;
#[cfg(target_arch = "x86_64")]
use crate::neighbour_rows::half_columns_avx2;
use crate::neighbour_rows::{columns, field, lane, NeighbourRow};
use crate::neighbours::CellGrid;
use crate::pair_buffer::{scan, Neighbours, Pad, PairPass, L};
use crate::params::{DensityDiffusion, Params, Viscosity};
use crate::particles::{ParticleKind, Particles};
use crate::simd::{self, SimdLevel};
use crate::soa::Soa3;
use crate::terms::density_diffusion::{fourtakas_pair, molteni_pair, Hydrostatic};
use crate::terms::sps::SpsConstants;
use crate::terms::{continuity, momentum, sps, viscosity};
use rayon::prelude::*;

/// Constants of the pair terms in `f32`, derived once from [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairConstants {
    pub kernel: Wendland,
    /// Particle mass, kg.
    pub mass: f32,
    /// η², m².
    pub eta2: f32,
    /// α·c0·h between fluid particles, m²/s.
    pub alpha_c0_h: f32,
    /// α·boundary_factor·c0·h against boundary particles, m²/s (both 0 under laminar + SPS).
    pub alpha_c0_h_bound: f32,
    /// Laminar + SPS viscosity (`None`: artificial viscosity).
    pub laminar: Option<LaminarConstants>,
    pub diffusion: DiffusionKind,
    /// δ·2h·c0, m²/s.
    pub ddt_coef: f32,
    pub hydrostatic: Hydrostatic,
    /// Gravity, m/s² (for the hydrostatic density difference).
    pub gravity: [f32; 3],
}

/// Constants of the laminar + SPS viscosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaminarConstants {
    /// 4ν between fluid particles, m²/s.
    pub nu4: f32,
    /// 4ν·boundary_factor against boundary particles, m²/s.
    pub nu4_bound: f32,
    pub sps: SpsConstants,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffusionKind {
    None,
    Molteni,
    Fourtakas,
}

impl PairConstants {
    pub fn new(p: &Params) -> Self {
        let (alpha, alpha_bound, laminar) = match p.settings.viscosity {
            Viscosity::Artificial(v) => (v.alpha, v.alpha * v.boundary_factor, None),
            Viscosity::LaminarSps(v) => (
                0.0,
                0.0,
                Some(LaminarConstants { nu4: (4.0 * v.nu) as f32, nu4_bound: (4.0 * v.nu * v.boundary_factor) as f32, sps: SpsConstants::new(p.dp, p.dim) }),
            ),
        };
        let (diffusion, delta) = match p.settings.diffusion {
            DensityDiffusion::None => (DiffusionKind::None, 0.0),
            DensityDiffusion::Molteni { delta } => (DiffusionKind::Molteni, delta),
            DensityDiffusion::Fourtakas { delta } => (DiffusionKind::Fourtakas, delta),
        };
        PairConstants {
            kernel: Wendland::new(p.h, p.dim),
            mass: p.mass as f32,
            eta2: p.eta2 as f32,
            alpha_c0_h: (alpha * p.c0 * p.h) as f32,
            alpha_c0_h_bound: (alpha_bound * p.c0 * p.h) as f32,
            laminar,
            diffusion,
            ddt_coef: (delta * 2.0 * p.h * p.c0) as f32,
            hydrostatic: Hydrostatic::new(p.rho0, p.b, p.gamma),
            gravity: p.gravity.map(|g| g as f32),
        }
    }
}

/// Rates of change from one interaction pass, per particle in sorted order.
#[derive(Clone, Debug, Default)]
pub struct Rates {
    /// dv/dt without gravity, m/s².
    pub ace: Soa3<f32>,
    /// dρ/dt, kg/(m³·s).
    pub arc: Vec<f32>,
    /// max_b max(0, v_ab·r_ab)/(r² + η²), 1/s.
    pub visc_dt: Vec<f32>,
    /// The work arrays of [`PairScheme::Symmetric`], kept between calls so that a step allocates
    /// nothing.
    pub(crate) scratch: crate::symmetric_pairs::PairScratch,
}

impl Rates {
    pub fn resize(&mut self, n: usize) {
        self.ace.resize(n, [0.0; 3]);
        self.arc.resize(n, 0.0);
        self.visc_dt.resize(n, 0.0);
    }
}

/// Per-particle fields of a stage, computed once before the pair loop.
#[derive(Clone, Debug, Default)]
pub struct StageFields {
    /// Pressure from the equation of state, Pa.
    pub press: Vec<f32>,
    /// P/ρ, m²/s².
    pub p_over_rho: Vec<f32>,
    /// 1/ρ, m³/kg.
    pub inv_rho: Vec<f32>,
    /// What each particle is to the pair loop (`boundary::code`: fluid, mDBC, DBC, switched off),
    /// a number so that the loop can blend on it.
    pub wall_code: Vec<f32>,
    /// Velocity, density and the three fields above, one row per particle, as the pair passes
    /// read their neighbours (`neighbour_rows.rs`).
    pub rows: Vec<NeighbourRow>,
}

impl StageFields {
    /// Fill from the densities, kinds and objects' boundary conditions; `mdbc_on` is the mDBC
    /// pass's on/off state (sorted order), when any object uses mDBC.
    pub fn compute(&mut self, eos: &Tait, p: &Particles, conditions: &[BoundaryCondition], mdbc_on: Option<&[u8]>) {
        let n = p.len();
        self.press.resize(n, 0.0);
        self.p_over_rho.resize(n, 0.0);
        self.inv_rho.resize(n, 0.0);
        self.wall_code.resize(n, 0.0);
        self.rows.resize(n, NeighbourRow::default());
        // Tasks of FIELDS_TASK particles, each a plain loop per field (the per-particle closure of
        // a zipped parallel iterator was a call per particle), the same values.
        const FIELDS_TASK: usize = 4096;
        (
            self.press.par_chunks_mut(FIELDS_TASK),
            self.p_over_rho.par_chunks_mut(FIELDS_TASK),
            self.inv_rho.par_chunks_mut(FIELDS_TASK),
            self.wall_code.par_chunks_mut(FIELDS_TASK),
            self.rows.par_chunks_mut(FIELDS_TASK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(t, (press, p_over_rho, inv_rho, codes, rows))| {
                let (start, r) = (t * FIELDS_TASK, t * FIELDS_TASK..t * FIELDS_TASK + press.len());
                let rho = &p.rho[r.clone()];
                press.iter_mut().zip(rho).for_each(|(pr, &r)| *pr = eos.pressure(r));
                for (((ir, pr), &r), &press) in inv_rho.iter_mut().zip(p_over_rho.iter_mut()).zip(rho).zip(press.iter()) {
                    *ir = 1.0 / r;
                    *pr = press * *ir;
                }
                let (kind, object) = (&p.kind[r.clone()], &p.object[r.clone()]);
                for (k, wc) in codes.iter_mut().enumerate() {
                    *wc = wall_code(kind[k], conditions[object[k] as usize], mdbc_on.map_or(1, |on| on[start + k]));
                }
                let (vx, vy, vz) = (&p.vel.x[r.clone()], &p.vel.y[r.clone()], &p.vel.z[r]);
                for (k, row) in rows.iter_mut().enumerate() {
                    *row = NeighbourRow::new([vx[k], vy[k], vz[k]], rho[k], inv_rho[k], p_over_rho[k], codes[k]);
                }
            });
    }

    pub fn memory_bytes(&self) -> usize {
        4 * (self.press.capacity() + self.p_over_rho.capacity() + self.inv_rho.capacity() + self.wall_code.capacity())
            + std::mem::size_of::<NeighbourRow>() * self.rows.capacity()
    }
}

/// The `boundary::code` of one particle.
#[inline]
pub fn wall_code(kind: ParticleKind, condition: BoundaryCondition, mdbc_on: u8) -> f32 {
    match (kind, condition) {
        (ParticleKind::Fluid, _) => code::FLUID,
        (ParticleKind::Boundary, BoundaryCondition::Dbc) => code::DBC,
        (ParticleKind::Boundary, BoundaryCondition::Mdbc(_)) if mdbc_on != 0 => code::MDBC,
        (ParticleKind::Boundary, BoundaryCondition::Mdbc(_)) => code::OFF,
        (ParticleKind::Floating, BoundaryCondition::Dbc) => code::FLOAT_DBC,
        (ParticleKind::Floating, BoundaryCondition::Mdbc(_)) => code::FLOAT_MDBC,
    }
}

/// What the pass reads, all in sorted order.
pub struct InteractionInput<'a> {
    pub grid: &'a CellGrid,
    pub kind: &'a [ParticleKind],
    pub vel: &'a Soa3<f32>,
    pub rho: &'a [f32],
    pub fields: &'a StageFields,
    /// τ/ρ² of each particle under laminar + SPS (`sps_stress.rs`; zero for all but fluid
    /// particles); empty otherwise.
    pub tau: &'a [[f32; 6]],
}

/// Sums of one particle.
#[derive(Clone, Copy, Default)]
struct Sums {
    ace: [f32; 3],
    arc: f32,
    visc_dt: f32,
}

/// Particles per parallel task. Each chunk is its own task (`with_max_len(1)`): left to itself,
/// rayon cuts a range into about two pieces per thread and cuts further only a piece another
/// thread steals, so in a pass whose cost varies along the sorted order (wall particles cheap,
/// fluid dear) one thread waits on the other's last piece. From 1 to 2 threads the pass scaled
/// 1.81–1.84× that way and 1.97–2.02× chunk by chunk (`cargo bench --bench threads`, 2-vCPU AMD
/// EPYC Zen 5; BENCHMARKS.md); the chunks' results are the same either way.
const CHUNK: usize = 128;

/// How the pass visits the pairs. Both compute the same terms and differ only by rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PairScheme {
    /// Each particle gathers its own sums over all its neighbours (this file): every pair is
    /// computed twice, once for each particle.
    #[default]
    Gather,
    /// Each pair computed once, for both particles (`symmetric_pairs.rs`): on an AVX2 CPU 11.7–13.5 %
    /// less CPU time at 2.6e5–8.1e5 particles of CaseDambreak, little or none at 4e4 and on the
    /// 3D Stolle scene, more on scenes of mostly wall particles; with AVX-512 12–15 % more at 4e4,
    /// 1.7 % less at 3.1e5 (BENCHMARKS.md), measured before the gather's grouped candidate scan
    /// ([`CandidateScan`]) gave it 18–34 % more particle-steps per CPU-second there.
    Symmetric,
}

impl PairScheme {
    /// The scheme the environment variable `DEBRIS_SPH_PAIRS` names (`gather`, `symmetric`), which
    /// takes precedence over a case's choice (to run a whole test suite with either); `None` when
    /// it is unset or names neither.
    pub fn from_env() -> Option<Self> {
        match std::env::var("DEBRIS_SPH_PAIRS").as_deref() {
            Ok("symmetric") => Some(PairScheme::Symmetric),
            Ok("gather") => Some(PairScheme::Gather),
            _ => None,
        }
    }

    /// The scheme's name as the case file writes it (`formulation.pairs`).
    pub fn name(self) -> &'static str {
        match self {
            PairScheme::Gather => "gather",
            PairScheme::Symmetric => "symmetric",
        }
    }
}

/// How the gathers find their neighbour candidates: this pass's for fluid and DBC wall
/// particles, the mDBC pass's for ghost nodes. Both ways fill each neighbour buffer with the
/// same entries, bit for bit, so no result depends on the choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CandidateScan {
    /// Each particle (or node) scans its own 3 × 3 rows of cells.
    PerParticle,
    /// The particles (or nodes) of one quarter of a cell share one scan of the candidates
    /// within 2h of their bounding box, and each keeps its own from that list
    /// (`group_scan.rs`). AVX-512 and AVX2; the baseline scans per particle.
    Grouped,
}

impl CandidateScan {
    /// `Grouped`, or `PerParticle` when the environment variable `DEBRIS_SPH_SCAN` is
    /// `particle` (to time one against the other; read once).
    pub fn from_env() -> Self {
        static SCAN: std::sync::OnceLock<CandidateScan> = std::sync::OnceLock::new();
        *SCAN.get_or_init(|| match std::env::var("DEBRIS_SPH_SCAN").as_deref() {
            Ok("particle") => CandidateScan::PerParticle,
            _ => CandidateScan::Grouped,
        })
    }
}

/// Run the pass over all particles into `out`, with the vector instructions this CPU has.
pub fn compute(c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    compute_at(simd::level(), PairScheme::Gather, c, inp, out)
}

/// [`compute`] at a chosen instruction level (for tests and benchmarks; a level the CPU lacks
/// falls back to the baseline) with a chosen [`PairScheme`].
pub fn compute_at(level: SimdLevel, scheme: PairScheme, c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    compute_scan(level, scheme, CandidateScan::from_env(), c, inp, out)
}

/// [`compute_at`] with a chosen [`CandidateScan`] (for the test that the two agree).
pub fn compute_scan(level: SimdLevel, scheme: PairScheme, cscan: CandidateScan, c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    out.resize(inp.rho.len());
    let level = if level > simd::level() { SimdLevel::Baseline } else { level };
    assert!(c.laminar.is_none() || inp.tau.len() == inp.rho.len(), "laminar + SPS needs the SPS stresses of this stage");
    if scheme == PairScheme::Symmetric {
        return crate::symmetric_pairs::compute_at(level, c, inp, out);
    }
    if c.laminar.is_some() {
        match c.diffusion {
            DiffusionKind::None => run::<0, { visc::LAMINAR_SPS }>(level, cscan, c, inp, out),
            DiffusionKind::Molteni => run::<1, { visc::LAMINAR_SPS }>(level, cscan, c, inp, out),
            DiffusionKind::Fourtakas => run::<2, { visc::LAMINAR_SPS }>(level, cscan, c, inp, out),
        }
    } else {
        match c.diffusion {
            DiffusionKind::None => run::<0, { visc::ARTIFICIAL }>(level, cscan, c, inp, out),
            DiffusionKind::Molteni => run::<1, { visc::ARTIFICIAL }>(level, cscan, c, inp, out),
            DiffusionKind::Fourtakas => run::<2, { visc::ARTIFICIAL }>(level, cscan, c, inp, out),
        }
    }
}

/// Which viscous term the pair passes compile in (their `VISC` const parameter).
pub(crate) mod visc {
    pub const ARTIFICIAL: u8 = 0;
    pub const LAMINAR_SPS: u8 = 1;
}

fn run<const DDT: u8, const VISC: u8>(level: SimdLevel, cscan: CandidateScan, c: &PairConstants, inp: &InteractionInput, out: &mut Rates) {
    let grouped = cscan == CandidateScan::Grouped;
    let (ax, ay, az) = out.ace.split_mut();
    ax.par_chunks_mut(CHUNK)
        .zip(ay.par_chunks_mut(CHUNK))
        .zip(az.par_chunks_mut(CHUNK))
        .zip(out.arc.par_chunks_mut(CHUNK))
        .zip(out.visc_dt.par_chunks_mut(CHUNK))
        .enumerate()
        .with_max_len(1)
        .for_each(|(chunk, ((((ax, ay), az), arc), vdt))| {
            let o = ChunkOut { base: chunk * CHUNK, ax, ay, az, arc, vdt };
            match level {
                // SAFETY: `level` only names instruction sets `simd::level()` detected on this CPU.
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx512 if grouped => with_group_candidates(|gc| unsafe { chunk_avx512::<DDT, VISC>(c, inp, o, Some(gc)) }),
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx512 => unsafe { chunk_avx512::<DDT, VISC>(c, inp, o, None) },
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx2 if grouped => with_group_candidates(|gc| unsafe { chunk_avx2::<DDT, VISC>(c, inp, o, Some(gc)) }),
                #[cfg(target_arch = "x86_64")]
                SimdLevel::Avx2 => unsafe { chunk_avx2::<DDT, VISC>(c, inp, o, None) },
                _ => chunk_generic::<DDT, VISC, { scan::SCALAR }>(c, inp, o, None),
            }
        });
}

/// One task's slice of the outputs.
struct ChunkOut<'a> {
    base: usize,
    ax: &'a mut [f32],
    ay: &'a mut [f32],
    az: &'a mut [f32],
    arc: &'a mut [f32],
    vdt: &'a mut [f32],
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,popcnt")]
unsafe fn chunk_avx512<const DDT: u8, const VISC: u8>(c: &PairConstants, inp: &InteractionInput, o: ChunkOut, gc: Option<&mut GroupCandidates>) {
    chunk_generic::<DDT, VISC, { scan::AVX512 }>(c, inp, o, gc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn chunk_avx2<const DDT: u8, const VISC: u8>(c: &PairConstants, inp: &InteractionInput, o: ChunkOut, gc: Option<&mut GroupCandidates>) {
    chunk_generic::<DDT, VISC, { scan::AVX2 }>(c, inp, o, gc)
}

/// One task's particles in order. With `gc` (given with `SCAN` = AVX-512 or AVX2), each cell's
/// run of fluid particles in the chunk, and of DBC wall particles within reach of fluid, goes
/// to [`cell_groups`] instead of particle by particle.
#[inline(always)]
fn chunk_generic<const DDT: u8, const VISC: u8, const SCAN: u8>(
    c: &PairConstants,
    inp: &InteractionInput,
    mut o: ChunkOut,
    mut gc: Option<&mut GroupCandidates>,
) {
    let mut nb = Neighbours::new();
    let (g, len) = (inp.grid, o.ax.len());
    let mut k = 0;
    while k < len {
        let a = o.base + k;
        let wc = inp.fields.wall_code[a];
        #[cfg(target_arch = "x86_64")]
        if let Some(gc) = gc.as_deref_mut() {
            // A cell's fluid particles come first, then its boundary particles: a fluid
            // particle met here starts the cell's fluid run within this chunk, a DBC one the
            // rest of its boundary run.
            let cell = g.cell[a] as usize;
            let group_end = if wc == code::FLUID {
                Some(g.cell_start[2 * cell + 1] as usize)
            } else if wc == code::DBC && g.fluid_in_reach(a) {
                Some(g.cell_start[2 * cell + 2] as usize)
            } else {
                None
            };
            if let Some(end) = group_end {
                let end = end.min(o.base + len);
                // SAFETY: `gc` is given only with SCAN = AVX512 or AVX2, instantiated from
                // `chunk_avx512` and `chunk_avx2`, which run only on CPUs with those.
                unsafe {
                    if wc == code::FLUID {
                        cell_groups::<DDT, VISC, SCAN, false>(c, inp, a, end, &mut nb, gc, &mut o)
                    } else {
                        cell_groups::<DDT, VISC, SCAN, true>(c, inp, a, end, &mut nb, gc, &mut o)
                    }
                };
                k = end - o.base;
                continue;
            }
        }
        o.store(k, particle_sums::<DDT, VISC, SCAN>(c, inp, a, wc, &mut nb));
        k += 1;
    }
}

/// One particle's sums, from its own scan, by what it is.
#[inline(always)]
fn particle_sums<const DDT: u8, const VISC: u8, const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, a: usize, wc: f32, nb: &mut Neighbours) -> Sums {
    if wc == code::FLUID {
        fluid_particle::<DDT, VISC, SCAN>(c, inp, a, nb)
    } else if !inp.grid.fluid_in_reach(a) {
        // A wall or floating particle's pairs are all with fluid, and none is within reach.
        Sums::default()
    } else if wc == code::DBC {
        boundary_particle::<SCAN>(c, inp, a, nb)
    } else if wc == code::FLOAT_DBC || wc == code::FLOAT_MDBC {
        floating_particle::<VISC, SCAN>(c, inp, a, nb)
    } else {
        // mDBC wall particles take their density from the mDBC pass, not by continuity.
        Sums::default()
    }
}

/// One task's outputs.
impl ChunkOut<'_> {
    #[inline(always)]
    fn store(&mut self, k: usize, s: Sums) {
        self.ax[k] = s.ace[0];
        self.ay[k] = s.ace[1];
        self.az[k] = s.ace[2];
        self.arc[k] = s.arc;
        self.vdt[k] = s.visc_dt;
    }
}

/// The particles `start..end` of one cell, all in this chunk: its fluid particles
/// (`DBC_WALLS` false), or its boundary particles (`DBC_WALLS` true; within reach of fluid),
/// of which the DBC wall particles are grouped and the others scan for themselves. The members
/// are grouped by quarter of the cell (the halves along x and along z): a group shares one
/// [`GroupCandidates::scan_box`] and each member keeps its neighbours with
/// [`GroupCandidates::keep_within`], the same buffer as its own scan's, bit for bit. A lone
/// member, a group whose list overflows and a member with more than `CAP − L` neighbours scan
/// for themselves. (Octants, halving y as well, ran no faster: BENCHMARKS.md.)
///
/// # Safety
/// The CPU must have the instructions `SCAN` names (AVX-512 F, VL, DQ, BW; or AVX2), FMA and
/// POPCNT.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn cell_groups<const DDT: u8, const VISC: u8, const SCAN: u8, const DBC_WALLS: bool>(
    c: &PairConstants,
    inp: &InteractionInput,
    start: usize,
    end: usize,
    nb: &mut Neighbours,
    gc: &mut GroupCandidates,
    o: &mut ChunkOut,
) {
    let (g, wall_code) = (inp.grid, &inp.fields.wall_code);
    let cell = g.cell[start];
    let half = (0.5 * g.shape.cell_size) as f32;
    let support2 = c.kernel.support2;
    // Counting sort of the members by quarter (at most CHUNK of them); the others first.
    let quarter = |m: usize| (g.posc.x[m] >= half) as usize | ((g.posc.z[m] >= half) as usize) << 1;
    let mut first = [0usize; 5];
    for m in start..end {
        if !DBC_WALLS || wall_code[m] == code::DBC {
            first[quarter(m) + 1] += 1;
        } else {
            o.store(m - o.base, particle_sums::<DDT, VISC, SCAN>(c, inp, m, wall_code[m], nb));
        }
    }
    for k in 0..4 {
        first[k + 1] += first[k];
    }
    let mut order = [0u32; CHUNK];
    let mut fill = first;
    for m in start..end {
        if !DBC_WALLS || wall_code[m] == code::DBC {
            let k = quarter(m);
            order[fill[k]] = m as u32;
            fill[k] += 1;
        }
    }
    for k in 0..4 {
        let members = &order[first[k]..first[k + 1]];
        let shared = members.len() >= 2 && {
            let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
            for &m in members {
                let p = g.posc.get(m as usize);
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
            gc.scan_box::<DBC_WALLS, SCAN>(g, lo, hi, cell, support2)
        };
        for &m in members {
            let m = m as usize;
            let s = if !(shared && gc.keep_within::<SCAN>(g.posc.get(m), support2, nb)) {
                particle_sums::<DDT, VISC, SCAN>(c, inp, m, wall_code[m], nb)
            } else if DBC_WALLS {
                let mut pass = boundary_pass::<SCAN>(c, inp, m);
                nb.pad(Pad { index: m as u32, r: 0.0 });
                pass.pairs(nb);
                boundary_sums(&pass, inp, m)
            } else {
                let mut pass = fluid_pass::<DDT, VISC, SCAN>(c, inp, m);
                nb.pad(Pad { index: m as u32, r: 0.0 });
                pass.pairs(nb);
                fluid_sums(&pass)
            };
            o.store(m - o.base, s);
        }
    }
}

/// Per-lane partial sums (also those of `symmetric_pairs.rs`).
#[derive(Clone, Copy)]
pub(crate) struct Lanes {
    pub(crate) ax: [f32; L],
    pub(crate) ay: [f32; L],
    pub(crate) az: [f32; L],
    pub(crate) cont: [f32; L],
    pub(crate) ddt: [f32; L],
    pub(crate) visc: [f32; L],
    pub(crate) bound: [f32; L],
}

impl Lanes {
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        Lanes { ax: [0.0; L], ay: [0.0; L], az: [0.0; L], cont: [0.0; L], ddt: [0.0; L], visc: [0.0; L], bound: [0.0; L] }
    }

    /// Lane j's acceleration += w·r_ab (w: the factor of r_ab, 1/s²).
    #[inline(always)]
    fn add_ace(&mut self, j: usize, w: f32, r: [f32; 3]) {
        self.ax[j] += w * r[0];
        self.ay[j] += w * r[1];
        self.az[j] += w * r[2];
    }

    /// Lane j's acceleration += w·r_ab + v (v in m/s²).
    #[inline(always)]
    fn add_ace_plus(&mut self, j: usize, w: f32, r: [f32; 3], v: [f32; 3]) {
        self.ax[j] += w * r[0] + v[0];
        self.ay[j] += w * r[1] + v[1];
        self.az[j] += w * r[2] + v[2];
    }
}

#[inline(always)]
pub(crate) fn lane_sum(v: &[f32; L]) -> f32 {
    v.iter().sum()
}

#[inline(always)]
pub(crate) fn lane_max(v: &[f32; L]) -> f32 {
    v.iter().fold(0.0f32, |m, &x| m.max(x))
}

/// A fluid particle's pair pass over its neighbours.
struct FluidPass<'a, 'b, const DDT: u8, const VISC: u8, const SCAN: u8> {
    c: &'a PairConstants,
    inp: &'a InteractionInput<'b>,
    va: [f32; 3],
    rho_a: f32,
    pr_a: f32,
    inv_ra: f32,
    /// τ_a/ρ_a² (laminar + SPS only).
    tau_a: [f32; 6],
    lam: LaminarConstants,
    s: Lanes,
}

impl<const DDT: u8, const VISC: u8, const SCAN: u8> PairPass for FluidPass<'_, '_, DDT, VISC, SCAN> {
    const FLUID_ONLY: bool = false;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        #[cfg(target_arch = "x86_64")]
        if SCAN == scan::AVX2 {
            // One half of the lanes at a time, over all the groups: each lane sums the same
            // neighbours in the same order (the same bits), and only one half's sums and
            // temporaries compete for AVX2's sixteen registers (2-6 % less CPU on AMD Zen 3,
            // BENCHMARKS.md).
            // SAFETY: `SCAN` = AVX2 names instructions this CPU has (see `columns`).
            unsafe {
                self.half_pairs::<0>(nb);
                self.half_pairs::<8>(nb);
            }
            return;
        }
        let fl = self.inp.fields;
        for grp in 0..nb.groups() {
            // SAFETY: every index in the buffer is a particle of this stage, and `SCAN` names
            // instructions this CPU has (see `columns`).
            let col = unsafe { columns::<SCAN>(&fl.rows, nb.idx.get_unchecked(grp * L..)) };
            for j in 0..L {
                let k = grp * L + j;
                // SAFETY: k < CAP + L.
                let (b, rx, ry, rz) =
                    unsafe { (*nb.idx.get_unchecked(k) as i32 as isize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k)) };
                // SAFETY: b is a particle of this stage (the buffer's entry k, lane j of `col`).
                let row = unsafe { lane::<SCAN>(&col, &fl.rows, b as usize, j) };
                self.pair(j, b, [rx, ry, rz], row);
            }
        }
    }
}

impl<const DDT: u8, const VISC: u8, const SCAN: u8> FluidPass<'_, '_, DDT, VISC, SCAN> {
    /// The lanes `J0..J0 + 8` over every group of the buffer (AVX2).
    ///
    /// # Safety
    /// The CPU must have AVX2; every index in the buffer must be a particle of this stage.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn half_pairs<const J0: usize>(&mut self, nb: &Neighbours) {
        let rows = &self.inp.fields.rows;
        for grp in 0..nb.groups() {
            let col = half_columns_avx2(rows.as_ptr(), nb.idx.as_ptr().add(grp * L + J0));
            for j in 0..8 {
                let k = grp * L + J0 + j;
                let (b, rx, ry, rz) = (*nb.idx.get_unchecked(k) as i32 as isize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k));
                self.pair(J0 + j, b, [rx, ry, rz], std::array::from_fn(|f| col[f][j]));
            }
        }
    }

    /// Lane `j`'s terms with neighbour `b` at `r` = x_a − x_b, its fields `row`.
    #[inline(always)]
    fn pair(&mut self, j: usize, b: isize, r: [f32; 3], row: [f32; 8]) {
        let (c, inp) = (self.c, self.inp);
        let (va, rho_a, pr_a, inv_ra, m) = (self.va, self.rho_a, self.pr_a, self.inv_ra, c.mass);
        let s = &mut self.s;
        let [rx, ry, rz] = r;
        let (inv_rb, pr_b, rho_b, wc, vbx, vby, vbz) =
            (row[field::INV_RHO], row[field::P_OVER_RHO], row[field::RHO], row[field::WALL_CODE], row[field::VX], row[field::VY], row[field::VZ]);
        // What b is (`boundary::code`): fluid, an mDBC or DBC wall (α·boundary factor), an
        // mDBC wall switched off (ignored), or a floating body (α as fluid, no diffusion).
        let is_b = code::wall(wc);
        let on = code::visible(wc);
        let is_dbc = code::dbc(wc);
        let r2 = rx * rx + ry * ry + rz * rz;
        let f = on * c.kernel.grad_factor(r2.sqrt());
        let vol_b = m * inv_rb;
        let dv_r = (va[0] - vbx) * rx + (va[1] - vby) * ry + (va[2] - vbz) * rz;
        let inv_r2e = 1.0 / (r2 + c.eta2);
        s.cont[j] += continuity::pair(vol_b, f, dv_r);
        let pf = momentum::pressure_factor(m, pr_a, pr_b, inv_ra, inv_rb);
        if VISC == visc::ARTIFICIAL {
            let alpha = c.alpha_c0_h + is_b * (c.alpha_c0_h_bound - c.alpha_c0_h);
            let vf = viscosity::monaghan_factor(alpha, m, dv_r, inv_r2e, rho_a, rho_b);
            s.add_ace(j, -(pf + vf) * f, [rx, ry, rz]);
        } else {
            // SAFETY: `tau` has one entry per particle (asserted by `compute_at`).
            let tb = unsafe { *inp.tau.as_ptr().offset(b) };
            let ta = self.tau_a;
            let t = [ta[0] + tb[0], ta[1] + tb[1], ta[2] + tb[2], ta[3] + tb[3], ta[4] + tb[4], ta[5] + tb[5]];
            let lam = &self.lam;
            let nu4 = lam.nu4 + is_b * (lam.nu4_bound - lam.nu4);
            let dv = [va[0] - vbx, va[1] - vby, va[2] - vbz];
            let v = sps::pair_acceleration(nu4, m, f, [rx, ry, rz], r2, inv_r2e, rho_a, rho_b, dv, t);
            s.add_ace_plus(j, -pf * f, [rx, ry, rz], v);
        }
        s.visc[j] = s.visc[j].max(on * viscosity::dt_term(dv_r, inv_r2e));
        s.bound[j] = s.bound[j].max(is_dbc);
        // Diffusion with fluid and mDBC wall neighbours: DualSPHysics skips floating
        // ones, and turns it off next to DBC (f is 0 for a switched-off one).
        let diffusing = code::diffusing(wc);
        if DDT == 1 {
            s.ddt[j] += diffusing * molteni_pair(rho_a, inv_rb, m, f * r2 * inv_r2e);
        } else if DDT == 2 {
            let gz = -(c.gravity[0] * rx + c.gravity[1] * ry + c.gravity[2] * rz);
            s.ddt[j] += diffusing * fourtakas_pair(rho_a, rho_b, c.hydrostatic.rho_h(gz), vol_b, f * r2 * inv_r2e);
        }
    }
}

/// A fluid particle against all its neighbours.
#[inline(always)]
fn fluid_particle<const DDT: u8, const VISC: u8, const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, a: usize, nb: &mut Neighbours) -> Sums {
    let mut pass = fluid_pass::<DDT, VISC, SCAN>(c, inp, a);
    nb.gather::<_, SCAN>(inp.grid, inp.grid.posc.get(a), inp.grid.cell[a], c.kernel.support2, 0, Pad { index: a as u32, r: 0.0 }, &mut pass);
    fluid_sums(&pass)
}

/// Fluid particle `a`'s pass, its sums at zero.
#[inline(always)]
fn fluid_pass<'a, 'b, const DDT: u8, const VISC: u8, const SCAN: u8>(
    c: &'a PairConstants,
    inp: &'a InteractionInput<'b>,
    a: usize,
) -> FluidPass<'a, 'b, DDT, VISC, SCAN> {
    let fl = inp.fields;
    FluidPass::<DDT, VISC, SCAN> {
        c,
        inp,
        va: inp.vel.get(a),
        rho_a: inp.rho[a],
        pr_a: fl.p_over_rho[a],
        inv_ra: fl.inv_rho[a],
        tau_a: if VISC == visc::LAMINAR_SPS { inp.tau[a] } else { [0.0; 6] },
        lam: c.laminar.unwrap_or(NO_LAMINAR),
        s: Lanes::zero(),
    }
}

/// A fluid particle's sums from its pass over all its neighbours.
#[inline(always)]
fn fluid_sums<const DDT: u8, const VISC: u8, const SCAN: u8>(pass: &FluidPass<DDT, VISC, SCAN>) -> Sums {
    let (c, s) = (pass.c, &pass.s);
    let near_dbc = lane_max(&s.bound) > 0.0;
    let diffusion = if near_dbc { 0.0 } else { c.ddt_coef * lane_sum(&s.ddt) };
    Sums { ace: [lane_sum(&s.ax), lane_sum(&s.ay), lane_sum(&s.az)], arc: pass.rho_a * lane_sum(&s.cont) + diffusion, visc_dt: lane_max(&s.visc) }
}

/// A DBC boundary particle's pass: continuity from its fluid neighbours (Crespo et al. 2007).
struct BoundaryPass<'a, 'b, const SCAN: u8> {
    c: &'a PairConstants,
    inp: &'a InteractionInput<'b>,
    va: [f32; 3],
    s: Lanes,
}

impl<const SCAN: u8> PairPass for BoundaryPass<'_, '_, SCAN> {
    const FLUID_ONLY: bool = true;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        let (c, inp, va, m) = (self.c, self.inp, self.va, self.c.mass);
        let s = &mut self.s;
        for grp in 0..nb.groups() {
            // SAFETY: as in `FluidPass::pairs`.
            let col = unsafe { columns::<SCAN>(&inp.fields.rows, nb.idx.get_unchecked(grp * L..)) };
            for j in 0..L {
                let k = grp * L + j;
                // SAFETY: k < CAP + L, and b is a particle of this stage (lane j of `col`).
                let (b, rx, ry, rz) = unsafe { (*nb.idx.get_unchecked(k) as usize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k)) };
                let row = unsafe { lane::<SCAN>(&col, &inp.fields.rows, b, j) };
                let (inv_rb, vbx, vby, vbz) = (row[field::INV_RHO], row[field::VX], row[field::VY], row[field::VZ]);
                let r2 = rx * rx + ry * ry + rz * rz;
                let f = c.kernel.grad_factor(r2.sqrt());
                let dv_r = (va[0] - vbx) * rx + (va[1] - vby) * ry + (va[2] - vbz) * rz;
                s.cont[j] += continuity::pair(m * inv_rb, f, dv_r);
                s.visc[j] = s.visc[j].max(viscosity::dt_term(dv_r, 1.0 / (r2 + c.eta2)));
            }
        }
    }
}

/// Placeholder constants for the artificial-viscosity passes (never read there).
pub(crate) const NO_LAMINAR: LaminarConstants = LaminarConstants { nu4: 0.0, nu4_bound: 0.0, sps: SpsConstants { smag: 0.0, blin: 0.0 } };

/// A floating-body particle's pass: the pressure and viscous forces of its fluid neighbours
/// (the exact reaction of what they feel from it), and continuity for DBC bodies. Contacts with
/// walls and other bodies are the body dynamics' business, not SPH's (DualSPHysics with an
/// external solver does the same).
struct FloatingPass<'a, 'b, const VISC: u8, const SCAN: u8> {
    c: &'a PairConstants,
    inp: &'a InteractionInput<'b>,
    va: [f32; 3],
    rho_a: f32,
    pr_a: f32,
    inv_ra: f32,
    lam: LaminarConstants,
    s: Lanes,
}

impl<const VISC: u8, const SCAN: u8> PairPass for FloatingPass<'_, '_, VISC, SCAN> {
    const FLUID_ONLY: bool = true;

    #[inline(always)]
    fn pairs(&mut self, nb: &Neighbours) {
        let (c, inp) = (self.c, self.inp);
        let (va, rho_a, pr_a, inv_ra, m) = (self.va, self.rho_a, self.pr_a, self.inv_ra, c.mass);
        let s = &mut self.s;
        for grp in 0..nb.groups() {
            // SAFETY: as in `FluidPass::pairs`.
            let col = unsafe { columns::<SCAN>(&inp.fields.rows, nb.idx.get_unchecked(grp * L..)) };
            for j in 0..L {
                let k = grp * L + j;
                // SAFETY: as in `FluidPass::pairs`.
                let (b, rx, ry, rz) =
                    unsafe { (*nb.idx.get_unchecked(k) as i32 as isize, *nb.rx.get_unchecked(k), *nb.ry.get_unchecked(k), *nb.rz.get_unchecked(k)) };
                // SAFETY: as in `FluidPass::pairs`.
                let row = unsafe { lane::<SCAN>(&col, &inp.fields.rows, b as usize, j) };
                let (inv_rb, pr_b, rho_b, vbx, vby, vbz) =
                    (row[field::INV_RHO], row[field::P_OVER_RHO], row[field::RHO], row[field::VX], row[field::VY], row[field::VZ]);
                let r2 = rx * rx + ry * ry + rz * rz;
                let f = c.kernel.grad_factor(r2.sqrt());
                let dv_r = (va[0] - vbx) * rx + (va[1] - vby) * ry + (va[2] - vbz) * rz;
                let inv_r2e = 1.0 / (r2 + c.eta2);
                s.cont[j] += continuity::pair(m * inv_rb, f, dv_r);
                let pf = momentum::pressure_factor(m, pr_a, pr_b, inv_ra, inv_rb);
                if VISC == visc::ARTIFICIAL {
                    let vf = viscosity::monaghan_factor(c.alpha_c0_h, m, dv_r, inv_r2e, rho_a, rho_b);
                    s.add_ace(j, -(pf + vf) * f, [rx, ry, rz]);
                } else {
                    // A body particle has no SPS stress of its own; its fluid neighbour's counts
                    // (DualSPHysics does the same). SAFETY: as for `FluidPass`.
                    let tb = unsafe { *inp.tau.as_ptr().offset(b) };
                    let dv = [va[0] - vbx, va[1] - vby, va[2] - vbz];
                    let v = sps::pair_acceleration(self.lam.nu4, m, f, [rx, ry, rz], r2, inv_r2e, rho_a, rho_b, dv, tb);
                    s.add_ace_plus(j, -pf * f, [rx, ry, rz], v);
                }
                s.visc[j] = s.visc[j].max(viscosity::dt_term(dv_r, inv_r2e));
            }
        }
    }
}

/// A floating-body particle against its fluid neighbours.
#[inline(always)]
fn floating_particle<const VISC: u8, const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, a: usize, nb: &mut Neighbours) -> Sums {
    let fl = inp.fields;
    let mut pass = FloatingPass::<VISC, SCAN> {
        c,
        inp,
        va: inp.vel.get(a),
        rho_a: inp.rho[a],
        pr_a: fl.p_over_rho[a],
        inv_ra: fl.inv_rho[a],
        lam: c.laminar.unwrap_or(NO_LAMINAR),
        s: Lanes::zero(),
    };
    nb.gather::<_, SCAN>(inp.grid, inp.grid.posc.get(a), inp.grid.cell[a], c.kernel.support2, 0, Pad { index: a as u32, r: 0.0 }, &mut pass);
    let s = &pass.s;
    Sums { ace: [lane_sum(&s.ax), lane_sum(&s.ay), lane_sum(&s.az)], arc: pass.rho_a * lane_sum(&s.cont), visc_dt: lane_max(&s.visc) }
}

/// A DBC boundary particle: continuity from its fluid neighbours.
#[inline(always)]
fn boundary_particle<const SCAN: u8>(c: &PairConstants, inp: &InteractionInput, a: usize, nb: &mut Neighbours) -> Sums {
    let mut pass = boundary_pass::<SCAN>(c, inp, a);
    nb.gather::<_, SCAN>(inp.grid, inp.grid.posc.get(a), inp.grid.cell[a], c.kernel.support2, 0, Pad { index: a as u32, r: 0.0 }, &mut pass);
    boundary_sums(&pass, inp, a)
}

/// DBC particle `a`'s pass, its sums at zero.
#[inline(always)]
fn boundary_pass<'a, 'b, const SCAN: u8>(c: &'a PairConstants, inp: &'a InteractionInput<'b>, a: usize) -> BoundaryPass<'a, 'b, SCAN> {
    BoundaryPass { c, inp, va: inp.vel.get(a), s: Lanes::zero() }
}

/// A DBC particle's sums from its pass over its fluid neighbours.
#[inline(always)]
fn boundary_sums<const SCAN: u8>(pass: &BoundaryPass<SCAN>, inp: &InteractionInput, a: usize) -> Sums {
    Sums { ace: [0.0; 3], arc: inp.rho[a] * lane_sum(&pass.s.cont), visc_dt: lane_max(&pass.s.visc) }
}
