//! Contact materials and their pairing (Chrono's SMC composition, as the Stolle et al. 2018
//! study used through DualSPHysics): effective Young's and shear moduli from both sides,
//! restitution and friction the smaller of the two.

/// A material as a case states it.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Coefficient of restitution e (normal), 0–1.
    pub restitution: f64,
    /// Coefficient of friction μ.
    pub friction: f64,
}

/// The contact parameters of a pair of materials.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairMaterial {
    /// E* = [(1 − ν1²)/E1 + (1 − ν2²)/E2]⁻¹, Pa.
    pub e_star: f64,
    /// G* = [2(2 − ν1)(1 + ν1)/E1 + 2(2 − ν2)(1 + ν2)/E2]⁻¹, Pa.
    pub g_star: f64,
    pub restitution: f64,
    pub friction: f64,
    /// Normal damping ratio of the Hertz law that gives `restitution` (`contact::damping_ratio`).
    pub damping_ratio: f64,
}

impl PairMaterial {
    pub fn new(a: &Material, b: &Material) -> Self {
        let inv_e = |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
        let inv_g = |m: &Material| 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
        PairMaterial {
            e_star: 1.0 / (inv_e(a) + inv_e(b)),
            g_star: 1.0 / (inv_g(a) + inv_g(b)),
            restitution: a.restitution.min(b.restitution),
            damping_ratio: crate::contact::damping_ratio(a.restitution.min(b.restitution)),
            friction: a.friction.min(b.friction),
        }
    }
}
