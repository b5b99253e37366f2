//! Wendland C2: normalisation, gradient against finite differences, compact support.

use sph_core::kernel::Wendland;
use sph_core::Dim;

/// ∫ W dV over a fine grid (midpoint rule), 3D and 2D.
#[test]
fn kernel_integrates_to_one() {
    let h = 0.01;
    for dim in [Dim::Two, Dim::Three] {
        let k = Wendland::new(h, dim);
        let n = 120;
        let d = 4.0 * h / n as f64;
        let mut sum = 0.0;
        let nz = if dim == Dim::Three { n } else { 1 };
        for i in 0..n {
            for j in 0..n {
                for l in 0..nz {
                    let x = -2.0 * h + (i as f64 + 0.5) * d;
                    let y = -2.0 * h + (j as f64 + 0.5) * d;
                    let z = if dim == Dim::Three { -2.0 * h + (l as f64 + 0.5) * d } else { 0.0 };
                    let r = (x * x + y * y + z * z).sqrt();
                    sum += k.w(r as f32) as f64;
                }
            }
        }
        let vol = if dim == Dim::Three { d * d * d } else { d * d };
        let integral = sum * vol;
        assert!((integral - 1.0).abs() < 2e-3, "{dim:?}: ∫W = {integral}");
    }
}

#[test]
fn gradient_matches_finite_differences() {
    let h = 0.02;
    for dim in [Dim::Two, Dim::Three] {
        let k = Wendland::new(h, dim);
        for i in 1..40 {
            let r = i as f64 * 2.0 * h / 40.0;
            let e = 1e-3 * h;
            let dwdr = (k.w((r + e) as f32) as f64 - k.w((r - e) as f32) as f64) / (2.0 * e);
            let f = k.grad_factor(r as f32) as f64 * r;
            let scale = k.grad_factor(0.0).abs() as f64 * h;
            assert!((f - dwdr).abs() < 2e-3 * scale, "{dim:?} r/h = {}: F·r = {f}, dW/dr = {dwdr}", r / h);
        }
    }
}

#[test]
fn compact_support_and_peak() {
    let h = 0.05;
    let k = Wendland::new(h, Dim::Three);
    assert_eq!(k.w((2.0 * h) as f32), 0.0);
    assert_eq!(k.w((2.5 * h) as f32), 0.0);
    let peak = 21.0 / (16.0 * std::f64::consts::PI * h * h * h);
    assert!((k.w(0.0) as f64 / peak - 1.0).abs() < 1e-6);
    assert!(k.grad_factor((2.0 * h) as f32).abs() < 1e-3);
    assert!(k.grad_factor(h as f32) < 0.0, "W decreases with r");
}

#[test]
fn w_and_grad_factor_are_the_single_evaluations_bit_for_bit() {
    // r from 0 to past the support, runs of neighbouring f32s between strides, at several h and
    // in both dimensions: the shared evaluation the mDBC ghost pass uses gives exactly W(r), F(r).
    for dim in [Dim::Two, Dim::Three] {
        for h in [0.001f64, 0.0173, 0.026, 0.35] {
            let k = Wendland::new(h, dim);
            let (mut r, end) = (0.0f32, (2.2 * h) as f32);
            let step = end / 300_000.0;
            let mut n = 0;
            while r <= end {
                let (w, f) = k.w_and_grad_factor(r);
                assert_eq!(w.to_bits(), k.w(r).to_bits(), "W at r = {r}, h = {h}");
                assert_eq!(f.to_bits(), k.grad_factor(r).to_bits(), "F at r = {r}, h = {h}");
                // The next f32s after r, then a stride: neighbouring roundings and the whole range.
                r = if n % 64 < 8 { f32::from_bits(r.to_bits() + 1) } else { r + step };
                n += 1;
            }
            assert!(n > 300_000);
        }
    }
}
