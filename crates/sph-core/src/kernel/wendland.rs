//! Wendland C2 kernel (Wendland 1995, Adv. Comput. Math. 4:389), as DualSPHysics uses it
//! (Domínguez et al. 2022, eq. 3; PHYSICS.md, "Kernel").

use crate::params::Dim;
use std::f64::consts::PI;

/// W(q) = α_D (1 − q/2)⁴ (2q + 1), q = r/h ≤ 2, α_D = 21/(16π h³) in 3D, 7/(4π h²) in 2D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wendland {
    /// Smoothing length h, m.
    pub h: f32,
    inv_h: f32,
    alpha_d: f32,
    /// −5 α_D / h², the factor of F(r).
    grad_coef: f32,
    /// (2h)², m².
    pub support2: f32,
}

impl Wendland {
    pub fn new(h: f64, dim: Dim) -> Self {
        let alpha_d = match dim {
            Dim::Three => 21.0 / (16.0 * PI * h * h * h),
            Dim::Two => 7.0 / (4.0 * PI * h * h),
        };
        Wendland { h: h as f32, inv_h: (1.0 / h) as f32, alpha_d: alpha_d as f32, grad_coef: (-5.0 * alpha_d / (h * h)) as f32, support2: (4.0 * h * h) as f32 }
    }

    /// W(r), 1/m³ (1/m² in 2D). Zero beyond r = 2h (branch-free, so that it vectorises).
    #[inline(always)]
    pub fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        self.alpha_d * t2 * t2 * (2.0 * q + 1.0)
    }

    /// F(r) = (1/r) dW/dr = −5 α_D / h² · (1 − q/2)³, so that ∇_a W_ab = F(r)·r_ab. Zero
    /// beyond r = 2h.
    #[inline(always)]
    pub fn grad_factor(&self, r: f32) -> f32 {
        let t = (1.0 - 0.5 * r * self.inv_h).max(0.0);
        self.grad_coef * t * t * t
    }

    /// W(r) and F(r) from one (1 − q/2): the same bits as [`Self::w`] and
    /// [`Self::grad_factor`] (0.5·(r/h) and (0.5·r)/h round to the same number, halving being
    /// exact), for a pass that needs both.
    #[inline(always)]
    pub fn w_and_grad_factor(&self, r: f32) -> (f32, f32) {
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        (self.alpha_d * t2 * t2 * (2.0 * q + 1.0), self.grad_coef * t * t * t)
    }
}
