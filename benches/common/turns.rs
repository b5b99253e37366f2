//! Timing in turn: a simulation advanced by one block of steps on a chosen pool, so that benches
//! which compare pools or variants take their blocks alternately and a shared machine's drift
//! falls on every count alike (`threads.rs`, `mdbc_turns.rs`).

use rayon::ThreadPool;
use sph_core::Simulation;
use std::time::Instant;

/// Steps per block.
pub const BLOCK: usize = 10;

/// Advance `sim` by [`BLOCK`] steps on `pool`: the wall time (s) and the steps taken.
pub fn block(pool: &ThreadPool, sim: &mut Simulation) -> (f64, u64) {
    let before = sim.stats().steps;
    let t = Instant::now();
    pool.install(|| (0..BLOCK).for_each(|_| _ = sim.step().unwrap()));
    (t.elapsed().as_secs_f64(), sim.stats().steps - before)
}
