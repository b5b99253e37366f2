//! Laminar viscosity (Lo & Shao 2002, as written by Dalrymple & Rogers 2006 and used by
//! DualSPHysics for `ViscoTreatment = 2`; PHYSICS.md, "Momentum"):
//! dv_a/dt ⊃ Σ_b m_b · 4ν (r_ab·∇_aW_ab) / ((ρ_a + ρ_b)(r² + η²)) · v_ab,
//! with ν the kinematic viscosity (m²/s), multiplied by the boundary factor against boundary
//! particles. Since ∇_aW_ab = F(r)·r_ab, r_ab·∇_aW_ab = F r² (< 0): the term pulls v_a towards v_b.

/// m_b · 4ν (r_ab·∇_aW_ab)/((ρ_a + ρ_b)(r² + η²)), the factor of v_ab (1/s). `nu4` = 4ν (m²/s),
/// `f_r2` = F(r)·r², `inv_r2_eta2` = 1/(r² + η²).
#[inline(always)]
pub fn factor(nu4: f32, m_b: f32, f_r2: f32, inv_r2_eta2: f32, rho_a: f32, rho_b: f32) -> f32 {
    m_b * nu4 * f_r2 * inv_r2_eta2 / (rho_a + rho_b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_factor_is_the_written_expression_and_damps_the_relative_velocity() {
        // F < 0 for the Wendland kernel, so the factor is negative: a particle faster than its
        // neighbour is slowed.
        let (nu4, m, f, r2, eta2, ra, rb) = (4.0e-6f32, 0.01, -50.0, 1.0e-4, 1.0e-6, 1000.0, 1010.0);
        let got = factor(nu4, m, f * r2, 1.0 / (r2 + eta2), ra, rb);
        let want = (m as f64) * 4.0e-6 * (f as f64) * 1.0e-4 / ((ra as f64 + rb as f64) * (1.0e-4 + 1.0e-6));
        assert!(((got as f64) - want).abs() < 1e-6 * want.abs(), "{got} vs {want}");
        assert!(got < 0.0);
    }
}
