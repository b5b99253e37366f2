// Multi-level exclusive prefix sum (Blelloch 1990) over u32, any size: level k scans blocks of
// 256 in place and writes each block's total to level k+1 (mode 0), up to a level of one block;
// then each level adds the scanned totals of the level above to its blocks (mode 1), top down.
// All levels live in one buffer at the offsets of `Level`.

struct Level {
    // Offset of this level's values and their count.
    off: u32,
    n: u32,
    // Offset of the level above (the block totals).
    out_off: u32,
    mode: u32,
}

@group(0) @binding(0) var<uniform> L: Level;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;

var<workgroup> tmp: array<u32, 256>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>,
        @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    let t = lid.x;
    if (L.mode == 1u) {
        if (i < L.n) {
            data[L.off + i] = data[L.off + i] + data[L.out_off + wid.x];
        }
        return;
    }
    var x = 0u;
    if (i < L.n) {
        x = data[L.off + i];
    }
    tmp[t] = x;
    workgroupBarrier();
    // Hillis–Steele inclusive scan in workgroup memory.
    for (var s = 1u; s < 256u; s = s * 2u) {
        var v = tmp[t];
        if (t >= s) {
            v = v + tmp[t - s];
        }
        workgroupBarrier();
        tmp[t] = v;
        workgroupBarrier();
    }
    if (i < L.n) {
        data[L.off + i] = tmp[t] - x;
    }
    if (t == 255u) {
        data[L.out_off + wid.x] = tmp[t];
    }
}
