//! The 2D dam break of `cases/dambreak-2d.toml` (column L = 0.146 m, H = 2L, dp = L/40): its surge
//! front against the Koshizuka & Oka MPS solution of the same idealised release, and against the
//! Martin & Moyce (1952) experiments and Koshizuka & Oka's (1996), for T = t·√(2g/L) ≤ 2.5.

use debris_sph::case::Case;
use sph_core::ParticleKind;
use std::path::Path;

#[path = "common/series.rs"]
mod series;
use series::interp;

fn read_csv(name: &str) -> Vec<(f64, f64)> {
    series::read_pairs("dambreak_surge_front", name)
}

#[test]
fn dambreak_front_matches_references() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/dambreak-2d.toml");
    let mut case = Case::from_path(&path).unwrap();
    let l: f64 = 0.146;
    let t_scale = (2.0 * 9.81 / l).sqrt();
    case.set_t_end(2.6 / t_scale, "test").unwrap();
    let mut built = case.build().unwrap();
    let dp = case.file.dp;
    let sim = &mut built.simulation;
    // The front: the leading fluid particle's x plus dp/2. Beside it, the front of the water at
    // least three particles deep: the far edge of the last dp-wide column along x that holds
    // three fluid particles or more (the floor is dry ahead of the surge).
    let (mut front, mut deep) = (vec![(0.0, 1.0)], vec![(0.0, 1.0)]);
    let bins = (4.0 * l / dp).ceil() as usize + 1; // the tank is 4L long
    let mut count = vec![0u32; bins];
    while sim.time() < 2.6 / t_scale {
        sim.step().unwrap();
        if sim.stats().steps.is_multiple_of(50) {
            let p = sim.particles();
            count.iter_mut().for_each(|c| *c = 0);
            let mut x = f64::MIN;
            for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
                x = x.max(p.pos.x[i]);
                count[((p.pos.x[i] / dp).max(0.0) as usize).min(bins - 1)] += 1;
            }
            let last_deep = count.iter().rposition(|&c| c >= 3).expect("the column is there");
            front.push((sim.time() * t_scale, (x + 0.5 * dp) / l));
            deep.push((sim.time() * t_scale, (last_deep + 1) as f64 * dp / l));
        }
    }
    // Z here / Z there − 1 at the reference points with T in [t_min, 2.5], printed; (smallest, largest).
    let ahead = |label: &str, points: &[(f64, f64)], t_min: f64| {
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for &(t, z) in points.iter().filter(|p| p.0 >= t_min && p.0 <= 2.5) {
            let e = interp(&front, t) / z - 1.0;
            println!("{label:8} T = {t:.3}: Z = {z:.3}, here {:.3} ({:+.1} %)", interp(&front, t), 100.0 * e);
            lo = lo.min(e);
            hi = hi.max(e);
        }
        (lo, hi)
    };
    let (mps_lo, mps_hi) = ahead("K&O MPS", &read_csv("koshizuka_oka1996_MPS_numerical_pysph.csv"), 0.8);
    let worst_mps = mps_lo.abs().max(mps_hi.abs());
    let mut mm: Vec<(f64, f64)> = read_csv("martin_moyce1952_n2_2_a1p125in.csv");
    mm.extend(read_csv("martin_moyce1952_n2_2_a2p25in.csv"));
    let (lo, hi) = ahead("M&M", &mm, f64::MIN);
    // Koshizuka & Oka's own experiment, with the case's column (L = 0.146 m): the MPS solution
    // above runs ahead of it too (by 7–17 % at its points for T 0.77–2.32).
    let (ko_lo, ko_hi) = ahead("K&O exp.", &read_csv("koshizuka_oka1996_exp_pysph.csv"), 0.7);
    // The surge's head is a few particles deep, not a film running ahead: the water three
    // particles deep is within 5 % of the leading particle at Martin & Moyce's points, so the
    // gap to the experiments does not hang on how the front is read.
    let film = mm.iter().filter(|p| p.0 <= 2.5).map(|&(t, _)| 1.0 - interp(&deep, t) / interp(&front, t)).fold(f64::MIN, f64::max);
    let (deep_lo, deep_hi) =
        mm.iter().filter(|p| p.0 <= 2.5).map(|&(t, z)| interp(&deep, t) / z - 1.0).fold((f64::MAX, f64::MIN), |(lo, hi), e| (lo.min(e), hi.max(e)));
    println!(
        "the water three particles deep: {:+.1} % .. {:+.1} % against Martin & Moyce, at most {:.1} % behind the leading particle",
        100.0 * deep_lo,
        100.0 * deep_hi,
        100.0 * film
    );
    assert!(film < 0.05, "the water three particles deep is {:.1} % behind the leading particle", 100.0 * film);
    println!(
        "worst against the MPS solution: {:.1} %; against Martin & Moyce: {:+.1} % .. {:+.1} %; against Koshizuka & Oka's experiment: {:+.1} % .. {:+.1} %",
        100.0 * worst_mps,
        100.0 * lo,
        100.0 * hi,
        100.0 * ko_lo,
        100.0 * ko_hi
    );
    // The same idealised problem solved by MPS: the front agrees within 5 %.
    assert!(worst_mps < 0.05, "front off the MPS solution by {:.1} %", 100.0 * worst_mps);
    // The experiments (finite gate removal, real floors) are slower than any instantaneous
    // inviscid release: the front must run ahead of them, by no more than 25 %.
    assert!(lo > 0.0 && hi < 0.25, "front against Martin & Moyce: {:+.1} % .. {:+.1} %", 100.0 * lo, 100.0 * hi);
    assert!(ko_lo > 0.0 && ko_hi < 0.25, "front against Koshizuka & Oka's experiment: {:+.1} % .. {:+.1} %", 100.0 * ko_lo, 100.0 * ko_hi);
    assert_eq!(sim.stats().removed_total(), 0);
}
