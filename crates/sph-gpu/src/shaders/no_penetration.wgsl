// Penetration control for the mDBC v2 walls (sph-core boundary/no_penetration.rs; DualSPHysics
// 5.4 NoPenetration). Between the second stage's interaction and the corrector, on set B through
// the sort's permutation: for each fluid particle a, the first-layer particles b of fixed or
// moving v2 walls (codes MDBC and OFF, slip mode ≥ 1; |g_b| < 1.75 dp) with |r_ab| < 1.25 dp
// and n·r_ab < 0.75 |g_b|, n = g_b/|g_b| (g_b the ghost vector, turned with its object's pose at
// t + dt/2); along every axis k with |n_k| > 1e-6 where (v_a,k − w_b,k)·n_k < 0 (w_b the wall's
// own velocity), Δv_k += −2 (v_a,k − w_b,k) n_k², averaged over those b. The corrector
// (symplectic.wgsl) then sets v^{n+1}_k = v^n_k + Δv_k, x^{n+1}_k = x^n_k + dt·v^{n+1}_k.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> bins: array<u32>;
@group(0) @binding(2) var<storage, read> perm: array<u32>;
@group(0) @binding(3) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> cell: array<u32>;
@group(0) @binding(6) var<storage, read> idcode: array<u32>;
// Per boundary id: ghost vector (xyz, m; w: slip mode 0 Vel0, 1 NoSlip, 2 FreeSlip), normal.
@group(0) @binding(7) var<storage, read> wall: array<vec4<f32>>;
// Per boundary id: rest position relative to its moving object's reference point, object slot
// + 1 in w (0: fixed); the moving objects' poses at t + dt/2.
@group(0) @binding(8) var<storage, read> rest_local: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read> poses: array<MovingPose>;
// Per slot: Δv (xyz, m/s) and the corrected axes as bits (w).
@group(0) @binding(10) var<storage, read_write> nopen: array<vec4<f32>>;
@group(0) @binding(11) var<storage, read_write> status: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let a = perm[i];
    let ida = idcode[a];
    if (is_removed(ida) || code_of(ida) != CODE_FLUID) {
        nopen[a] = vec4<f32>(0.0);
        return;
    }
    let pa = pos[a];
    let va = vel[a].xyz;
    let c = cell_coords(cell[a], P);
    let cs = P.cs;
    let radius = 1.25 * P.dp;
    let reach2 = radius * radius;
    let first_layer = 1.75 * P.dp;
    // Only the neighbour cells that can hold a point within 1.25 dp of a (a cell is wider than
    // that): the one below along an axis when a lies within 1.25 dp of its cell's lower face,
    // the one above likewise (sph-core CellGrid::for_each_cell_within; about 5 of the 27 in 3D).
    let x0 = vec3<i32>(select(0, lo(c.x), pa.x < radius), select(0, lo(c.y), pa.y < radius), select(0, lo(c.z), pa.z < radius));
    let x1 = vec3<i32>(
        select(0, hi(c.x, P.dimx), pa.x + radius > cs),
        select(0, hi(c.y, P.dimy), pa.y + radius > cs),
        select(0, hi(c.z, P.dimz), pa.z + radius > cs),
    );
    var sum = vec3<f32>(0.0);
    var count = vec3<u32>(0u);
    for (var dz = x0.z; dz <= x1.z; dz = dz + 1) {
        for (var dy = x0.y; dy <= x1.y; dy = dy + 1) {
            let row = cell_index(vec3<u32>(0u, u32(i32(c.y) + dy), u32(i32(c.z) + dz)), P);
            for (var dx = x0.x; dx <= x1.x; dx = dx + 1) {
                let nb = u32(i32(row) + i32(c.x) + dx);
                let o = vec3<f32>(pa.x + -f32(dx) * cs, pa.y + -f32(dy) * cs, pa.z + -f32(dz) * cs);
                for (var bi = bins[2u * nb + 1u]; bi < bins[2u * nb + 2u]; bi = bi + 1u) {
                    let b = perm[bi];
                    let idb = idcode[b];
                    let code = code_of(idb);
                    if (is_removed(idb) || (code != CODE_MDBC && code != CODE_OFF)) {
                        continue;
                    }
                    let id = idb & 0x0fffffffu;
                    let gv0 = wall[2u * id];
                    if (u32(gv0.w) == 0u) {
                        continue;
                    }
                    let r = o - pos[b].xyz;
                    if (!(dot(r, r) < reach2)) {
                        continue;
                    }
                    var gvec = gv0.xyz;
                    var wall_v = vec3<f32>(0.0);
                    if (id < arrayLength(&rest_local)) {
                        let rl = rest_local[id];
                        let mslot = u32(rl.w);
                        if (mslot > 0u) {
                            let q = poses[mslot - 1u];
                            let turn = pose_turn(q);
                            gvec = gvec * turn;
                            wall_v = pose_velocity(q, q.arm_ref.xyz + rl.xyz * turn);
                        }
                    }
                    let len = length(gvec);
                    if (!(len > 0.0 && len < first_layer)) {
                        continue;
                    }
                    let nrm = gvec / len;
                    if (dot(nrm, r) >= 0.75 * len) {
                        continue;
                    }
                    for (var k = 0u; k < 3u; k = k + 1u) {
                        let dv = va[k] - wall_v[k];
                        if (abs(nrm[k]) > 1e-6 && dv * nrm[k] < 0.0) {
                            count[k] = count[k] + 1u;
                            sum[k] = sum[k] - 2.0 * dv * nrm[k] * nrm[k];
                        }
                    }
                }
            }
        }
    }
    var out = vec4<f32>(0.0);
    var bits = 0u;
    for (var k = 0u; k < 3u; k = k + 1u) {
        if (count[k] > 0u) {
            bits = bits | (1u << k);
            out[k] = sum[k] / f32(count[k]);
        }
    }
    out.w = f32(bits);
    nopen[a] = out;
    if (bits != 0u) {
        atomicAdd(&status[ST_NOPEN], 1u);
    }
}
