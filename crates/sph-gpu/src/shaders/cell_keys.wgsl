// Cell keys (neighbours.rs, CellGrid::sort): each particle's cell from its cell-relative
// position, the position renormalised to the new cell's corner, and the sort key
// 2·cell + (not fluid) — fluid before boundary within a cell. Removed particles get the key of
// the removal bin after the last cell.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> cell: array<u32>;
@group(0) @binding(3) var<storage, read> idcode: array<u32>;
@group(0) @binding(4) var<storage, read_write> keys: array<u32>;

fn shift(x: f32, c: u32, dim: u32) -> i32 {
    let k = i32(clamp(floor(x / P.cs), -1.0e6, 1.0e6));
    return clamp(i32(c) + k, 0, i32(dim) - 1) - i32(c);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j = gid.x;
    if (j >= P.n) {
        return;
    }
    let id = idcode[j];
    let removal_bin = P.nbins - 2u;
    if (is_removed(id)) {
        keys[j] = removal_bin;
        return;
    }
    let c = cell_coords(cell[j], P);
    var p = pos[j];
    let d = vec3<i32>(shift(p.x, c.x, P.dimx), shift(p.y, c.y, P.dimy), shift(p.z, c.z, P.dimz));
    p.x = p.x - f32(d.x) * P.cs;
    p.y = p.y - f32(d.y) * P.cs;
    p.z = p.z - f32(d.z) * P.cs;
    let nc = vec3<u32>(vec3<i32>(c) + d);
    let ci = cell_index(nc, P);
    pos[j] = p;
    cell[j] = ci;
    keys[j] = 2u * ci + select(1u, 0u, code_of(id) == CODE_FLUID);
}
