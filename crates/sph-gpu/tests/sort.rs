//! The counting sort and its multi-level prefix sum against a CPU reference, on random keys and
//! sizes that are not multiples of the workgroup (256).

mod common;

use sph_gpu::pipelines::Pipelines;
use sph_gpu::sort::sort_keys;

/// Stable counting sort on the CPU: (bin starts with the total last, permutation).
fn reference(keys: &[u32], nbins: u32) -> (Vec<u32>, Vec<u32>) {
    let mut counts = vec![0u32; nbins as usize + 1];
    for &k in keys {
        counts[k as usize] += 1;
    }
    let mut starts = vec![0u32; nbins as usize + 1];
    let mut acc = 0;
    for b in 0..=nbins as usize {
        starts[b] = acc;
        acc += counts[b];
    }
    let mut cursor = starts.clone();
    let mut perm = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        perm[cursor[k as usize] as usize] = i as u32;
        cursor[k as usize] += 1;
    }
    (starts, perm)
}

#[test]
fn counting_sort_matches_the_cpu_on_random_keys() {
    let ctx = common::context();
    let pipes = Pipelines::new(&ctx).unwrap();
    let mut rng = common::Rng(0x9e3779b97f4a7c15);
    // (elements, bins): sizes off the workgroup multiples, bins from one to more than elements,
    // so that the prefix sum runs on one to three levels.
    let cases = [(1, 1), (1, 7), (255, 16), (257, 300), (10_001, 1_000), (10_001, 70_001), (300_000, 40_000), (300_000, 1_000), (300_000, 3)];
    for (n, nbins) in cases {
        let keys: Vec<u32> = (0..n).map(|_| rng.below(nbins)).collect();
        let (starts, perm) = reference(&keys, nbins);
        let (gs, gp) = sort_keys(&ctx, &pipes, &keys, nbins, true).unwrap();
        assert_eq!(gs, starts, "bin starts, n = {n}, {nbins} bins");
        let big = (0..nbins as usize).any(|b| starts[b + 1] - starts[b] > 1024);
        if !big {
            assert_eq!(gp, perm, "stable permutation, n = {n}, {nbins} bins");
        }
        {
            // Without the bin ordering: the same bins, each holding the same elements.
            let (us, mut up) = sort_keys(&ctx, &pipes, &keys, nbins, false).unwrap();
            assert_eq!(us, starts, "bin starts (unordered), n = {n}");
            for b in 0..nbins as usize {
                up[starts[b] as usize..starts[b + 1] as usize].sort_unstable();
            }
            assert_eq!(up, perm, "bins' contents (unordered), n = {n}, {nbins} bins");
        }
    }
}

#[test]
fn prefix_sum_of_a_single_full_bin() {
    // Every key in the last bin: the starts are all 0 but the total.
    let ctx = common::context();
    let pipes = Pipelines::new(&ctx).unwrap();
    let n = 70_000u32;
    let nbins = 65_537u32;
    let keys = vec![nbins - 1; n as usize];
    let (starts, perm) = sort_keys(&ctx, &pipes, &keys, nbins, false).unwrap();
    assert!(starts[..nbins as usize].iter().all(|&s| s == 0));
    assert_eq!(starts[nbins as usize], n);
    let mut p = perm.clone();
    p.sort_unstable();
    assert!(p.iter().enumerate().all(|(i, &v)| v == i as u32));
}
