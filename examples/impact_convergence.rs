//! Impact-force convergence for `cases/impact-2d.toml`: a dam break pushes a box into a fixed
//! block; the impact force (m·max|a_x|, Stolle et al. 2018) and the peak contact force on the
//! block as the time step (CFL) and the particle spacing are halved.
//!
//!     cargo run --release --example impact_convergence [-- dp1,dp2,... cfl1,cfl2,...]

use debris_sph::case::Case;
use debris_sph::run::body_summaries;
use std::path::Path;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let list =
        |i: usize, default: &[f64]| -> Vec<f64> { args.get(i).map_or(default.to_vec(), |s| s.split(',').map(|v| v.parse().expect("a number")).collect()) };
    let dps = list(1, &[0.01, 0.005]);
    let cfls = list(2, &[0.2, 0.1, 0.05]);
    println!("| dp [m] | CFL | steps | m·max\\|a_x\\| every substep [N] | at t [s] | m·max\\|Δv_x/Δt\\| at 1 kHz [N] | peak contact force from the block [N] | wall time [s] | coupling share |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for &dp in &dps {
        for &cfl in &cfls {
            let mut case = Case::from_path(Path::new("cases/impact-2d.toml"))?;
            case.set_dp(dp, "the study")?;
            case.file.constants.cfl = cfl;
            let built = case.build()?;
            let mut sim = built.simulation;
            let start = Instant::now();
            while sim.time() < built.t_end {
                sim.step()?;
            }
            let b = &body_summaries(&sim)[0];
            let block = b.contact_peaks.iter().find(|(n, _, _)| n == "block").cloned().unwrap_or(("block".into(), f64::NAN, f64::NAN));
            let wall = start.elapsed().as_secs_f64();
            let coupling_s = sim.body_dynamics().and_then(|d| d.as_any().downcast_ref::<coupling::RigidBodies>()).map_or(0.0, |w| w.time_spent);
            println!(
                "| {dp} | {cfl} | {} | {:.1} | {:.4} | {:.1} | {:.1} | {:.1} | {:.2} % |",
                sim.stats().steps,
                b.impact_force_x,
                b.impact_time,
                b.impact_force_x_sampled,
                block.1,
                wall,
                100.0 * coupling_s / wall
            );
        }
    }
    Ok(())
}
