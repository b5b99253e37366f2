//! The cost of mDBC against DBC per step, measured in turn so that a shared machine's drift falls
//! on every variant alike: the walls of `benches/mdbc.rs` (DBC as shipped with one layer, DBC and
//! mDBC with three, mDBC with its pass in the predictor only), each its own simulation of
//! `cases/dambreak-3d.toml` at dp = 0.015 m, advanced on one thread in blocks of 10 steps taken
//! in turn, to t ≈ 0.03 s. Two runs at once on two cores (`benches/mdbc-cost.sh`) share the
//! memory but not the host's load on each core; this shares the core and the minutes.
//!
//! `cargo bench --bench mdbc_turns` (about a minute; prints, no criterion statistics).

#[path = "common/turns.rs"]
mod turns;
#[path = "common/walls.rs"]
mod walls;

use walls::variant;

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let variants = [
        (1, "dbc", "", "DBC, 1 layer"),
        (3, "dbc", "", "DBC, 3 layers"),
        (3, "mdbc", "", "mDBC, 3 layers"),
        (3, "mdbc", "mdbc_corrector = false\n", "mDBC, 3 layers, pass in the predictor only"),
    ];
    let mut sims: Vec<_> = variants.iter().map(|&(layers, boundary, extra, _)| variant(layers, boundary, extra).build().unwrap().simulation).collect();
    // The first block allocates each step's arrays; it counts for none.
    sims.iter_mut().for_each(|s| _ = turns::block(&pool, s));
    let mut wall = [0.0f64; 4];
    let mut steps = [0u64; 4];
    while sims.iter().any(|s| s.time() < 0.03) {
        for (k, sim) in sims.iter_mut().enumerate() {
            let (s, n) = turns::block(&pool, sim);
            wall[k] += s;
            steps[k] += n;
        }
    }
    let per_step: Vec<f64> = (0..4).map(|k| wall[k] / steps[k] as f64).collect();
    for (k, &(_, _, _, name)) in variants.iter().enumerate() {
        println!("{name} ({} particles): {:.2} ms per step over {} steps", sims[k].particles().len(), 1e3 * per_step[k], steps[k]);
    }
    println!(
        "mDBC / DBC per step: {:.3} on walls of 3 layers each, {:.3} against DBC as shipped; the pass in the predictor only: {:.3} and {:.3}",
        per_step[2] / per_step[1],
        per_step[2] / per_step[0],
        per_step[3] / per_step[1],
        per_step[3] / per_step[0]
    );
}
