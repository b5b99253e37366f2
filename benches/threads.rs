//! 1 → 2 threads on the anchor (`cases/dambreak-3d.toml`, dp = 0.015 m, 0.1 s), measured so that
//! a shared machine's drift falls on both counts alike: one simulation advanced in blocks of 10
//! steps, the blocks taken in turn by a 1-thread and a 2-thread pool, and the interaction pass
//! alone (on the flowing state of the other benches) timed in turn on both pools. Separate runs
//! of the CLI at 1 and 2 threads, minutes apart, read the host's load as much as the code's.
//!
//! `cargo bench --bench threads` (about a minute; prints, no criterion statistics).

#[path = "common/flowing.rs"]
mod flowing;
#[path = "common/turns.rs"]
mod turns;

use debris_sph::case::Case;
use flowing::flowing_dambreak;
use sph_core::interaction::{self, InteractionInput, Rates, StageFields};
use std::path::Path;
use std::time::Instant;

fn main() {
    let pools: Vec<_> = [1, 2].iter().map(|&t| rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap()).collect();

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/dambreak-3d.toml");
    let mut case = Case::from_path(&path).unwrap();
    case.set_dp(0.015, "bench").unwrap();
    let mut sim = case.build().unwrap().simulation;
    // The first block allocates the step's arrays; it counts for neither pool.
    turns::block(&pools[0], &mut sim);
    let mut wall = [0.0f64; 2];
    let mut steps = [0u64; 2];
    let mut k = 0;
    while sim.time() < 0.1 {
        let (s, n) = turns::block(&pools[k % 2], &mut sim);
        wall[k % 2] += s;
        steps[k % 2] += n;
        k += 1;
    }
    let per_step = [wall[0] / steps[0] as f64, wall[1] / steps[1] as f64];
    println!(
        "steps of the anchor ({} particles, to t = {:.3} s in {} steps), in turn: 1 thread {:.3} ms per step ({} steps), 2 threads {:.3} ms ({} steps): {:.2}x",
        sim.particles().len(),
        sim.time(),
        sim.stats().steps,
        1e3 * per_step[0],
        steps[0],
        1e3 * per_step[1],
        steps[1],
        per_step[0] / per_step[1]
    );

    let mut sim = flowing_dambreak(0.015);
    sim.refresh().unwrap();
    let p = sim.particles();
    let conditions: Vec<_> = sim.objects().iter().map(|o| o.boundary).collect();
    let (grid, eos, pc) = (sim.grid(), sim.eos(), sim.pair_constants());
    let mut fields = StageFields::default();
    fields.compute(eos, p, &conditions, None);
    let mut rates = Rates::default();
    let mut pass = [0.0f64; 2];
    let (rounds, passes) = (10, 50);
    for _ in 0..rounds {
        for (k, pool) in pools.iter().enumerate() {
            let t = Instant::now();
            for _ in 0..passes {
                pool.install(|| {
                    let inp = InteractionInput { grid, kind: &p.kind, vel: &p.vel, rho: &p.rho, fields: &fields, tau: &[] };
                    interaction::compute(pc, &inp, &mut rates);
                })
            }
            pass[k] += t.elapsed().as_secs_f64();
        }
    }
    let n = (rounds * passes) as f64;
    println!(
        "interaction pass on the flowing state ({} particles), {rounds} rounds of {passes} passes in turn: 1 thread {:.3} ms, 2 threads {:.3} ms: {:.2}x",
        p.len(),
        1e3 * pass[0] / n,
        1e3 * pass[1] / n,
        pass[0] / pass[1]
    );
}
