//! What the pair passes of `interaction.rs` (fluid, DBC wall and floating particles) read of
//! each neighbour, packed in one 32-byte row per particle: velocity, density, 1/ρ, P/ρ and the
//! wall code ([`NeighbourRow`]), so that a pass loads each neighbour's row once where it
//! gathered up to seven arrays one lane at a time.
//!
//! With AVX-512 the L = 16 rows of one lane group are 16 loads of 256 bits, turned into the 8
//! columns (one field, 16 lanes each) by the classic 8 × 8 transpose run in both 256-bit halves
//! of a register at once (32 shuffles as written; the compiler picks its own, about as many),
//! where the seven gathers read 112 single floats. With AVX2, two 8 × 8 transposes. The values
//! are the same floats as the arrays', so the passes give the same bits either way (the unit
//! test below; `tests/simd_parity.rs` compares the levels). Measured in BENCHMARKS.md ("The
//! neighbour rows").

use crate::pair_buffer::{scan, L};

/// One particle's fields as its neighbours' pair terms read them (sorted order, one stage).
#[repr(C, align(32))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NeighbourRow(pub [f32; 8]);

/// The fields of a [`NeighbourRow`], by position.
pub mod field {
    /// Velocity, m/s.
    pub const VX: usize = 0;
    pub const VY: usize = 1;
    pub const VZ: usize = 2;
    /// Density, kg/m³.
    pub const RHO: usize = 3;
    /// 1/ρ, m³/kg.
    pub const INV_RHO: usize = 4;
    /// P/ρ, m²/s².
    pub const P_OVER_RHO: usize = 5;
    /// `boundary::code`.
    pub const WALL_CODE: usize = 6;
}

impl NeighbourRow {
    #[inline(always)]
    pub fn new(vel: [f32; 3], rho: f32, inv_rho: f32, p_over_rho: f32, wall_code: f32) -> Self {
        NeighbourRow([vel[0], vel[1], vel[2], rho, inv_rho, p_over_rho, wall_code, 0.0])
    }
}

/// The rows of the L particles `idx[0..L]`, as columns: `out[f][j]` is field `f` of particle
/// `idx[j]`, on the vector levels (`SCAN` = AVX-512 or AVX2, the caller's `pair_buffer::scan`
/// level). The baseline returns nothing to read: it takes each lane's row with [`lane`], one
/// row at a time, as a transposed copy would cost it more than it saves.
///
/// # Safety
/// Every `idx[j]` must index `rows`; with `SCAN` = AVX-512 or AVX2 the CPU must have those
/// instructions (the pair passes are instantiated with them only from functions that enable
/// them).
#[inline(always)]
pub(crate) unsafe fn columns<const SCAN: u8>(rows: &[NeighbourRow], idx: &[u32]) -> [[f32; L]; 8] {
    debug_assert!(idx.len() >= L && idx[..L].iter().all(|&i| (i as usize) < rows.len()));
    #[cfg(target_arch = "x86_64")]
    {
        if SCAN == scan::AVX512 {
            return columns_avx512(rows.as_ptr(), idx.as_ptr());
        }
        if SCAN == scan::AVX2 {
            return columns_avx2(rows.as_ptr(), idx.as_ptr());
        }
    }
    [[0.0; L]; 8]
}

/// Lane `j`'s neighbour `b`, its fields by [`field`]: from `col` (what [`columns`] gave for the
/// lane group) on the vector levels, from `b`'s row on the baseline.
///
/// # Safety
/// `b` must index `rows`, and `col` be [`columns`]'s result at the same `SCAN` for the group
/// holding `b` in lane `j`.
#[inline(always)]
pub(crate) unsafe fn lane<const SCAN: u8>(col: &[[f32; L]; 8], rows: &[NeighbourRow], b: usize, j: usize) -> [f32; 8] {
    if cfg!(target_arch = "x86_64") && (SCAN == scan::AVX512 || SCAN == scan::AVX2) {
        std::array::from_fn(|f| col[f][j])
    } else {
        rows.get_unchecked(b).0
    }
}

/// [`columns`] with AVX-512: register i holds row i in its low half and row i + 8 in its high
/// half; the 8 × 8 transpose of the AVX2 version then runs in both halves at once, its last
/// stage a masked 128-bit shuffle.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
#[inline]
unsafe fn columns_avx512(rows: *const NeighbourRow, idx: *const u32) -> [[f32; L]; 8] {
    use std::arch::x86_64::*;
    let row = |j: usize| _mm256_loadu_ps(rows.add(*idx.add(j) as usize) as *const f32);
    let z = |i: usize| _mm512_insertf32x8::<1>(_mm512_castps256_ps512(row(i)), row(i + 8));
    let (z0, z1, z2, z3, z4, z5, z6, z7) = (z(0), z(1), z(2), z(3), z(4), z(5), z(6), z(7));
    let (t0, t1) = (_mm512_unpacklo_ps(z0, z1), _mm512_unpackhi_ps(z0, z1));
    let (t2, t3) = (_mm512_unpacklo_ps(z2, z3), _mm512_unpackhi_ps(z2, z3));
    let (t4, t5) = (_mm512_unpacklo_ps(z4, z5), _mm512_unpackhi_ps(z4, z5));
    let (t6, t7) = (_mm512_unpacklo_ps(z6, z7), _mm512_unpackhi_ps(z6, z7));
    // Per 128-bit lane: s0 = field 0 of rows 0..4 | field 4 of rows 0..4 | field 0 of rows
    // 8..12 | field 4 of rows 8..12; s4 the same for rows 4..8 and 12..16; and so on.
    let s0 = _mm512_shuffle_ps::<0x44>(t0, t2);
    let s1 = _mm512_shuffle_ps::<0xEE>(t0, t2);
    let s2 = _mm512_shuffle_ps::<0x44>(t1, t3);
    let s3 = _mm512_shuffle_ps::<0xEE>(t1, t3);
    let s4 = _mm512_shuffle_ps::<0x44>(t4, t6);
    let s5 = _mm512_shuffle_ps::<0xEE>(t4, t6);
    let s6 = _mm512_shuffle_ps::<0x44>(t5, t7);
    let s7 = _mm512_shuffle_ps::<0xEE>(t5, t7);
    // Field f < 4: lanes 0 and 2 of s_f, lanes 0 and 2 of s_(f+4) in between; field f + 4: the
    // lanes 1 and 3 of both.
    let lo = |a: __m512, b: __m512| _mm512_mask_shuffle_f32x4::<0x80>(a, 0xF0F0, b, b);
    let hi = |a: __m512, b: __m512| _mm512_mask_shuffle_f32x4::<0x31>(b, 0x0F0F, a, a);
    let mut out = [[0.0f32; L]; 8];
    let cols = [lo(s0, s4), lo(s1, s5), lo(s2, s6), lo(s3, s7), hi(s0, s4), hi(s1, s5), hi(s2, s6), hi(s3, s7)];
    for (o, c) in out.iter_mut().zip(cols) {
        _mm512_storeu_ps(o.as_mut_ptr(), c);
    }
    out
}

/// [`columns`] with AVX2: the 8 × 8 transpose of [`half_columns_avx2`], once for each half of
/// the lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn columns_avx2(rows: *const NeighbourRow, idx: *const u32) -> [[f32; L]; 8] {
    let mut out = [[0.0f32; L]; 8];
    for half in 0..2 {
        let cols = half_columns_avx2(rows, idx.add(8 * half));
        for (o, c) in out.iter_mut().zip(cols) {
            o[8 * half..8 * half + 8].copy_from_slice(&c);
        }
    }
    out
}

/// The rows of the 8 particles `idx[0..8]` as columns, with AVX2: `out[f][j]` is field `f` of
/// particle `idx[j]` (the 8 × 8 transpose: unpack, shuffle, 128-bit permute). For a pass that
/// runs one half of its lanes at a time.
///
/// # Safety
/// Every `idx[j]`, j < 8, must index the rows at `rows`; the CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn half_columns_avx2(rows: *const NeighbourRow, idx: *const u32) -> [[f32; 8]; 8] {
    use std::arch::x86_64::*;
    let row = |j: usize| _mm256_loadu_ps(rows.add(*idx.add(j) as usize) as *const f32);
    let (r0, r1, r2, r3, r4, r5, r6, r7) = (row(0), row(1), row(2), row(3), row(4), row(5), row(6), row(7));
    let (t0, t1) = (_mm256_unpacklo_ps(r0, r1), _mm256_unpackhi_ps(r0, r1));
    let (t2, t3) = (_mm256_unpacklo_ps(r2, r3), _mm256_unpackhi_ps(r2, r3));
    let (t4, t5) = (_mm256_unpacklo_ps(r4, r5), _mm256_unpackhi_ps(r4, r5));
    let (t6, t7) = (_mm256_unpacklo_ps(r6, r7), _mm256_unpackhi_ps(r6, r7));
    let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
    let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
    let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
    let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
    let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
    let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
    let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
    let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
    let cols = [
        _mm256_permute2f128_ps::<0x20>(s0, s4),
        _mm256_permute2f128_ps::<0x20>(s1, s5),
        _mm256_permute2f128_ps::<0x20>(s2, s6),
        _mm256_permute2f128_ps::<0x20>(s3, s7),
        _mm256_permute2f128_ps::<0x31>(s0, s4),
        _mm256_permute2f128_ps::<0x31>(s1, s5),
        _mm256_permute2f128_ps::<0x31>(s2, s6),
        _mm256_permute2f128_ps::<0x31>(s3, s7),
    ];
    let mut out = [[0.0f32; 8]; 8];
    for (o, c) in out.iter_mut().zip(cols) {
        _mm256_storeu_ps(o.as_mut_ptr(), c);
    }
    out
}

#[cfg(test)]
mod tests {
    //! The vector transposes hand back exactly the rows' floats, lane for lane, at every level
    //! this CPU has.
    use super::*;
    use crate::simd::{self, SimdLevel};

    /// Every lane's fields as a pass reads them at level `SCAN` ([`columns`], then [`lane`]), as
    /// bits, field by field.
    ///
    /// # Safety
    /// As for [`columns`].
    unsafe fn read<const SCAN: u8>(rows: &[NeighbourRow], idx: &[u32; L]) -> [[u32; L]; 8] {
        let col = columns::<SCAN>(rows, idx);
        let by_lane: [[f32; 8]; L] = std::array::from_fn(|j| lane::<SCAN>(&col, rows, idx[j] as usize, j));
        std::array::from_fn(|f| std::array::from_fn(|j| by_lane[j][f].to_bits()))
    }

    #[test]
    fn columns_are_the_rows_transposed_at_every_level() {
        // Distinct floats in every field of every row (NaN and -0.0 bits included), so that a
        // lane or field out of place shows.
        let n = 1000;
        let rows: Vec<NeighbourRow> = (0..n).map(|i| NeighbourRow(std::array::from_fn(|f| f32::from_bits(0x3f80_0000 + (i * 8 + f) as u32)))).collect();
        let mut rows = rows;
        rows[7].0[3] = f32::NAN;
        rows[9].0[6] = -0.0;
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % n as u64) as u32
        };
        let mut checked = 0;
        for round in 0..500 {
            // Random indices, with repeats, the first and last rows, and all lanes alike.
            let idx: [u32; L] = match round {
                0 => [0; L],
                1 => [n as u32 - 1; L],
                2 => std::array::from_fn(|j| j as u32),
                3 => std::array::from_fn(|j| (n - 1 - j) as u32),
                _ => std::array::from_fn(|_| next()),
            };
            let want: [[u32; L]; 8] = std::array::from_fn(|f| std::array::from_fn(|j| rows[idx[j] as usize].0[f].to_bits()));
            // SAFETY: every index is below n; each level runs only when the CPU has it.
            unsafe {
                assert_eq!(read::<{ scan::SCALAR }>(&rows, &idx), want, "scalar, indices {idx:?}");
                #[cfg(target_arch = "x86_64")]
                {
                    if simd::level() >= SimdLevel::Avx2 {
                        assert_eq!(read::<{ scan::AVX2 }>(&rows, &idx), want, "AVX2, indices {idx:?}");
                        checked += 1;
                    }
                    if simd::level() >= SimdLevel::Avx512 {
                        assert_eq!(read::<{ scan::AVX512 }>(&rows, &idx), want, "AVX-512, indices {idx:?}");
                        checked += 1;
                    }
                }
            }
        }
        println!("{checked} vector transposes checked against the scalar one");
    }
}
