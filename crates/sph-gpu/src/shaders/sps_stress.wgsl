// The SPS stress pass (sph-core sps_stress.rs and terms/sps.rs; Dalrymple & Rogers 2006, as
// DualSPHysics' ComputeSpsTau): each fluid particle's velocity gradient
// ∇v_a = Σ_b V_b (v_b − v_a) ⊗ ∇_aW_ab over the neighbours the interaction pass sees (fluid,
// walls switched on, floating bodies; V_b = m/ρ_b), then τ_a/ρ_a² from the Smagorinsky eddy
// viscosity ν_t = (C_s Δ)² |S| and the Yoshizawa isotropic part C_I Δ² |S|²:
// τ_ij/ρ² = (1/ρ)(2ν_t S_ij − (2/3)(ν_t ∇·v + C_I Δ² |S|²) δ_ij). Other particles get zero.
// Runs after the mDBC pass and before the interaction of each stage when the case uses
// laminar + SPS (P.viscosity == 1).
//
// The gradient's six numbers follow DualSPHysics' tsymatrix3f: [xx, xy, xz, yy, yz, zz] with
// xx = ∂u/∂x and xy = ∂u/∂y + ∂v/∂x (1/s); τ/ρ² is stored in the same order, two vec4 per slot:
// (xx, xy, xz, yy), (yz, zz, 0, 0), m⁵/(kg·s²).
//
// Particles are visited in sorted order i, their data at slot i (first stage, after the
// reorder) or perm[i] (second stage, and before the gauges); τ is written at the slot.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> bins: array<u32>;
@group(0) @binding(2) var<storage, read> perm: array<u32>;
// Cell-relative position (m) and density (kg/m³).
@group(0) @binding(3) var<storage, read> pos: array<vec4<f32>>;
// Velocity (m/s) and P/ρ (m²/s²).
@group(0) @binding(4) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> cell: array<u32>;
@group(0) @binding(6) var<storage, read> idcode: array<u32>;
@group(0) @binding(7) var<storage, read_write> tau: array<vec4<f32>>;

struct Order {
    // 1: the data are in sorted order (after a reorder), perm is not read.
    direct: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(8) var<uniform> O: Order;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    let direct = O.direct != 0u;
    var a = i;
    if (!direct) {
        a = perm[i];
    }
    let ida = idcode[a];
    // Broken on purpose (debug bit 2, tests of the parity check only): no SPS stress.
    if (is_removed(ida) || code_of(ida) != CODE_FLUID || (P.debug & 4u) != 0u) {
        tau[2u * a] = vec4<f32>(0.0);
        tau[2u * a + 1u] = vec4<f32>(0.0);
        return;
    }
    let pa = pos[a];
    let va = vel[a].xyz;
    let m = P.mass;
    let c = cell_coords(cell[a], P);
    let cs = P.cs;
    var xx = 0.0;
    var xy = 0.0;
    var xz = 0.0;
    var yy = 0.0;
    var yz = 0.0;
    var zz = 0.0;
    for (var dz = lo(c.z); dz <= hi(c.z, P.dimz); dz = dz + 1) {
        for (var dy = lo(c.y); dy <= hi(c.y, P.dimy); dy = dy + 1) {
            let row = cell_index(vec3<u32>(0u, u32(i32(c.y) + dy), u32(i32(c.z) + dz)), P);
            for (var dx = lo(c.x); dx <= hi(c.x, P.dimx); dx = dx + 1) {
                let nb = u32(i32(row) + i32(c.x) + dx);
                let start = bins[2u * nb];
                let end = bins[2u * nb + 2u];
                // r_ab = posc_a − (posc_b + t), t = (cell_b − cell_a)·cs exactly: b placed in a's
                // cell frame first, as the CPU's scans (pair_buffer.rs) compute it.
                let t = vec3<f32>(f32(dx) * cs, f32(dy) * cs, f32(dz) * cs);
                for (var bi = start; bi < end; bi = bi + 1u) {
                    var b = bi;
                    if (!direct) {
                        b = perm[bi];
                    }
                    let pb = pos[b];
                    let rx = pa.x - (pb.x + t.x);
                    let ry = pa.y - (pb.y + t.y);
                    let rz = pa.z - (pb.z + t.z);
                    let r2 = rx * rx + ry * ry + rz * rz;
                    if (!(r2 < P.support2)) {
                        continue;
                    }
                    // Switched-off mDBC particles are invisible, as in the interaction pass.
                    let on = select(1.0, 0.0, code_of(idcode[b]) == CODE_OFF);
                    let f = on * grad_factor(sqrt(r2), P);
                    // V_b (v_b − v_a) F, times r_ab's components below.
                    let w = m * (1.0 / pb.w) * f;
                    let vb = vel[b].xyz;
                    let du = (vb.x - va.x) * w;
                    let dv = (vb.y - va.y) * w;
                    let dw = (vb.z - va.z) * w;
                    xx = xx + du * rx;
                    xy = xy + (du * ry + dv * rx);
                    xz = xz + (du * rz + dw * rx);
                    yy = yy + dv * ry;
                    yz = yz + (dv * rz + dw * ry);
                    zz = zz + dw * rz;
                }
            }
        }
    }
    // terms/sps.rs, tau_over_rho2, operation for operation.
    let pow1 = xx * xx + yy * yy + zz * zz;
    let prr = pow1 + pow1 + xy * xy + xz * xz + yz * yz;
    let visc_sps = P.sps_smag * sqrt(prr);
    let div_u = xx + yy + zz;
    let sps_k = (2.0 / 3.0) * visc_sps * div_u;
    let sps_blin = P.sps_blin * prr;
    let sum = -(sps_k + sps_blin);
    let two = visc_sps + visc_sps;
    let inv_rho = 1.0 / pa.w;
    tau[2u * a] = vec4<f32>(inv_rho * (two * xx + sum), inv_rho * (visc_sps * xy), inv_rho * (visc_sps * xz), inv_rho * (two * yy + sum));
    tau[2u * a + 1u] = vec4<f32>(inv_rho * (visc_sps * yz), inv_rho * (two * zz + sum), 0.0, 0.0);
}
