// Counting sort by key (neighbours.rs, CellGrid::sort), three modes of one pass:
// 0: count — each element takes its rank in its bin (atomic increment of the bin's count);
// (prefix_sum.wgsl then turns the counts into bin starts)
// 1: scatter — perm[start[key] + rank] = element;
// 2: order — each bin's elements put in ascending order, so that the result is the stable sort
//    (deterministic, like the CPU's) whatever order the atomics gave. An insertion sort per bin,
//    for bins of tens of elements (cells); the bins from `ordered` on, and any bin of more than
//    MAX_ORDERED elements, are left in the atomics' order.

struct SortParams {
    n: u32,
    nbins: u32,
    mode: u32,
    // Bins ordered by mode 2: 0..ordered.
    ordered: u32,
}

const MAX_ORDERED: u32 = 1024u;

@group(0) @binding(0) var<uniform> S: SortParams;
@group(0) @binding(1) var<storage, read> keys: array<u32>;
@group(0) @binding(2) var<storage, read_write> rank: array<u32>;
@group(0) @binding(3) var<storage, read_write> bins: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> perm: array<u32>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j = gid.x;
    if (S.mode == 0u) {
        if (j < S.n) {
            rank[j] = atomicAdd(&bins[keys[j]], 1u);
        }
    } else if (S.mode == 1u) {
        if (j < S.n) {
            perm[atomicLoad(&bins[keys[j]]) + rank[j]] = j;
        }
    } else {
        // One thread per bin: insertion sort of perm[start..end].
        if (j < S.ordered && j + 1u < S.nbins) {
            let start = atomicLoad(&bins[j]);
            var end = atomicLoad(&bins[j + 1u]);
            if (end - start > MAX_ORDERED) {
                end = start;
            }
            for (var a = start + 1u; a < end; a = a + 1u) {
                let v = perm[a];
                var b = a;
                loop {
                    if (b <= start) {
                        break;
                    }
                    let u = perm[b - 1u];
                    if (u <= v) {
                        break;
                    }
                    perm[b] = u;
                    b = b - 1u;
                }
                perm[b] = v;
            }
        }
    }
}
