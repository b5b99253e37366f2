//! Tait equation of state (Batchelor 1974; Monaghan 1994), Domínguez et al. 2022, eq. 9
//! (PHYSICS.md, "Constants of a case").

/// P = B[(ρ/ρ0)^γ − 1], B = c0² ρ0 / γ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait {
    /// ρ0, kg/m³.
    pub rho0: f32,
    /// B, Pa.
    pub b: f32,
    pub gamma: f32,
    inv_rho0: f32,
    /// γ as an integer when it is one (γ = 7 is the rule), for a fast power.
    gamma_int: Option<i32>,
}

impl Tait {
    pub fn new(rho0: f64, c0: f64, gamma: f64) -> Self {
        let gamma_int = (gamma.fract() == 0.0 && gamma.abs() < 64.0).then_some(gamma as i32);
        Tait { rho0: rho0 as f32, b: (c0 * c0 * rho0 / gamma) as f32, gamma: gamma as f32, inv_rho0: (1.0 / rho0) as f32, gamma_int }
    }

    /// Pressure, Pa, from density, kg/m³.
    #[inline(always)]
    pub fn pressure(&self, rho: f32) -> f32 {
        let ratio = rho * self.inv_rho0;
        let pow = match self.gamma_int {
            // γ = 7, the rule: the products of `powi` in its order, written out, so that a loop
            // of this law over particles can be vectorised.
            Some(7) => {
                let x2 = ratio * ratio;
                ratio * x2 * (x2 * x2)
            }
            Some(g) => powi(ratio, g),
            None => ratio.powf(self.gamma),
        };
        self.b * (pow - 1.0)
    }

    /// Density, kg/m³, from pressure, Pa (the inverse of [`Tait::pressure`]).
    pub fn density(&self, p: f64) -> f64 {
        self.rho0 as f64 * (1.0 + p / self.b as f64).powf(1.0 / self.gamma as f64)
    }
}

/// `x^n` by binary powering, inline: the products of the runtime library's `powi`
/// (`__powisf2`), in its order (x·x², then ·x⁴ for n = 7), where `f32::powi` with an exponent
/// known only at run time is a call per particle.
#[inline(always)]
fn powi(mut x: f32, n: i32) -> f32 {
    let mut k = n.unsigned_abs();
    let mut y = 1.0;
    loop {
        if k & 1 != 0 {
            y *= x;
        }
        k >>= 1;
        if k == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 {
        1.0 / y
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::Tait;

    /// The written-out γ = 7 law gives the bits of binary powering (`powi`, the law for any
    /// integer γ) at the densities from 500 to 1500 kg/m³ in steps of 2⁻¹⁰ kg/m³ (about a
    /// million values), for two sound speeds.
    #[test]
    fn pressure_gamma7_is_binary_powering_bit_for_bit() {
        for c0 in [34.3, 120.0] {
            let eos = Tait::new(1000.0, c0, 7.0);
            assert_eq!(eos.gamma_int, Some(7));
            let mut rho = 500.0f32;
            while rho <= 1500.0 {
                let general = eos.b * (super::powi(rho * eos.inv_rho0, 7) - 1.0);
                assert_eq!(eos.pressure(rho).to_bits(), general.to_bits(), "rho = {rho}, c0 = {c0}");
                rho += 1.0 / 1024.0;
            }
        }
        assert_eq!(Tait::new(1000.0, 30.0, 7.5).gamma_int, None);
    }
}
