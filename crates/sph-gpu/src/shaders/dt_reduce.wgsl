// Maxima for the variable time step (integrate/timestep.rs): max |a|² and max |v|² over fluid
// particles (a without gravity), max viscous term over all particles; reduced per workgroup in
// workgroup memory, then across workgroups by atomicMax on the bit patterns (monotonic for
// non-negative floats). symplectic.wgsl turns them into dt (common.wgsl, time_step).

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> idcode: array<u32>;
@group(0) @binding(3) var<storage, read> ace: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> visc: array<f32>;
@group(0) @binding(5) var<storage, read_write> status: array<atomic<u32>>;

var<workgroup> red: array<vec3<f32>, 256>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let j = gid.x;
    let t = lid.x;
    var m = vec3<f32>(0.0);
    if (j < P.n) {
        let id = idcode[j];
        if (!is_removed(id)) {
            m.z = visc[j];
            if (code_of(id) == CODE_FLUID) {
                let a = ace[j];
                let v = vel[j];
                m.x = a.x * a.x + a.y * a.y + a.z * a.z;
                m.y = v.x * v.x + v.y * v.y + v.z * v.z;
            }
        }
    }
    red[t] = m;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s = s / 2u) {
        if (t < s) {
            red[t] = max(red[t], red[t + s]);
        }
        workgroupBarrier();
    }
    if (t == 0u) {
        let r = red[0];
        atomicMax(&status[ST_A2], bitcast<u32>(r.x));
        atomicMax(&status[ST_V2], bitcast<u32>(r.y));
        atomicMax(&status[ST_VISC], bitcast<u32>(r.z));
    }
}
