//! Tait equation of state: round trip, reference values.

use sph_core::eos::Tait;

#[test]
fn tait_round_trip_and_reference() {
    let t = Tait::new(1000.0, 34.31, 7.0);
    assert!(t.pressure(1000.0).abs() < 1e-3);
    let b = 34.31f64 * 34.31 * 1000.0 / 7.0;
    assert!((t.b as f64 - b).abs() / b < 1e-6);
    for p in [-5000.0, 0.0, 1000.0, 2943.0, 50_000.0, 400_000.0] {
        let rho = t.density(p);
        let back = t.pressure(rho as f32) as f64;
        assert!((back - p).abs() < 1e-4 * b, "p = {p}: ρ = {rho}, P(ρ) = {back}");
    }
    // A non-integer exponent takes the general power.
    let t2 = Tait::new(1000.0, 20.0, 7.5);
    let rho = t2.density(3000.0);
    assert!((t2.pressure(rho as f32) as f64 - 3000.0).abs() < 0.05 * 20.0 * 20.0 * 1000.0 / 7.5 * 1e-4 * 100.0);
}

#[test]
fn tait_is_stiff_and_monotone() {
    let t = Tait::new(1000.0, 30.0, 7.0);
    let mut last = f32::NEG_INFINITY;
    for i in 0..100 {
        let rho = 950.0 + i as f32;
        let p = t.pressure(rho);
        assert!(p > last);
        last = p;
    }
    // dP/dρ at ρ0 is c0².
    let dpdr = (t.pressure(1000.1) - t.pressure(999.9)) as f64 / 0.2;
    assert!((dpdr / 900.0 - 1.0).abs() < 1e-2, "dP/dρ = {dpdr}");
}

#[test]
fn tait_integer_power_matches_the_library_power_bit_for_bit() {
    // The inline power must give f32::powi's bits (the runtime library's, with the exponent
    // hidden from the compiler), so that results did not change when it replaced the call.
    for g in [1, 2, 3, 4, 5, 6, 7, 8, 9, 12, -1, -3] {
        let t = Tait::new(1000.0, 30.0, g as f64);
        for i in 0..20_000 {
            let rho = 600.0 + 0.0371 * i as f32;
            let ratio = rho * (1.0 / 1000.0f64) as f32;
            let want = t.b * (ratio.powi(std::hint::black_box(g)) - 1.0);
            assert_eq!(t.pressure(rho).to_bits(), want.to_bits(), "γ = {g}, ρ = {rho}");
        }
    }
}
