// Prescribed motion of walls and obstacles (sph-core Simulation::place_moving,
// boundary/motion.rs): each particle of a moving object at the rigid transform of its rest
// position, x = c + R(x0 − c) + offset, with the velocity of the rigid motion, v = v_t + ω × (x −
// c − offset). Runs on set B after the predictor (pose at t + dt/2) and after the corrector (t + dt).
//
// Precision: a particle's rest position is stored relative to its object's reference point p
// (f32, small), and the pose gives p's place now as a cell and the f32 remainder in it (from f64
// on the host), so positions stay relative to a cell corner as everywhere else.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read_write> b_pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> b_vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> b_cell: array<u32>;
@group(0) @binding(4) var<storage, read> b_id: array<u32>;
// Per boundary id: x0 − p (m), and in w the moving-object slot + 1 (a float), 0 if it does not move.
@group(0) @binding(5) var<storage, read> rest_local: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> poses: array<MovingPose>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j = gid.x;
    if (j >= P.n) {
        return;
    }
    let idc = b_id[j];
    if (is_removed(idc) || code_of(idc) == CODE_FLUID) {
        return;
    }
    let id = idc & 0x0fffffffu;
    if (id >= arrayLength(&rest_local)) {
        return;
    }
    let rl = rest_local[id];
    let slot = u32(rl.w);
    if (slot == 0u) {
        return;
    }
    let q = poses[slot - 1u];
    let l = rl.xyz;
    let arm = vec3<f32>(dot(q.rot0.xyz, l), dot(q.rot1.xyz, l), dot(q.rot2.xyz, l));
    let cj = vec3<i32>(cell_coords(b_cell[j], P));
    let kc = vec3<i32>(q.cell.xyz);
    let posc = q.rem.xyz + vec3<f32>(kc - cj) * P.cs + arm;
    b_pos[j] = vec4<f32>(posc, b_pos[j].w);
    let v = pose_velocity(q, q.arm_ref.xyz + arm);
    b_vel[j] = vec4<f32>(v, b_vel[j].w);
}
