//! The state the CPU benches time: `cases/dambreak-3d.toml` at dp (m), 20 steps after the release,
//! so that the benches see a flowing state, not the rest state.

use debris_sph::case::Case;
use sph_core::Simulation;
use std::path::Path;

pub fn flowing_dambreak(dp: f64) -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/dambreak-3d.toml");
    let mut case = Case::from_path(&path).unwrap();
    case.set_dp(dp, "bench").unwrap();
    let mut sim = case.build().unwrap().simulation;
    for _ in 0..20 {
        sim.step().unwrap();
    }
    sim
}
