// Modified dynamic boundary condition, mDBC (sph-core boundary/mdbc.rs; English et al. 2021,
// Comp. Part. Mech. 9:1, eqs. 7–9). Every stage, before the interaction: each mDBC wall
// particle b gathers the fluid particles within 2h of its ghost node x_g = x_b + g (the mirror
// of b through the wall surface) and solves the first-order corrected interpolation
//
//   [ Σ V W      −Σ V W rᵀ    ] [ρ_g ]   [Σ m W ]
//   [ Σ V ∇W     −Σ V ∇W ⊗ rᵀ ] [∇ρ  ] = [Σ m ∇W],   r = x_g − x_f, V = m/ρ_f, ∇W = F(r)·r
//
// (4×4 in 3D, 3×3 in x–z in 2D) by Gauss–Jordan elimination with partial pivoting, then per
// slip mode: Vel0 (v1) ρ_b = ρ_g + ∇ρ·(x_b − x_g) when |det A| ≥ 1e-3, else the Shepard value
// Σ m W / Σ V W; NoSlip / FreeSlip (v2) ρ_g first-order when Σ V W ≥ 0.1, |det A| ≥ 1e-3 and
// dp²·‖A‖∞‖A⁻¹‖∞ ≤ 50, else max(ρ0, Shepard), then the hydrostatic correction from ghost to
// particle through the Tait law, and the wall velocity 2v_wall − v_g (no-slip) or v_g with its
// normal component mirrored (free-slip). A v2 wall particle whose ghost sees no fluid is switched
// off (code OFF; a floating body's never is). The density is clamped to [ρ0, rho_max]. On a
// moving object (a prescribed motion or a floating body) the ghost vector and the normal turn
// with the object's pose at the stage's time, v_wall and a_wall are the rigid motion's at the
// particle, and the hydrostatic correction uses g − a_wall; fixed walls have v_wall = a_wall = 0.

struct Order {
    direct: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> bins: array<u32>;
@group(0) @binding(2) var<storage, read> perm: array<u32>;
@group(0) @binding(3) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> cell: array<u32>;
@group(0) @binding(6) var<storage, read_write> idcode: array<u32>;
// Per boundary id: ghost vector (xyz, m; w: slip mode 0 Vel0, 1 NoSlip, 2 FreeSlip), unit
// normal into the fluid (xyz).
@group(0) @binding(7) var<storage, read> wall: array<vec4<f32>>;
@group(0) @binding(8) var<uniform> O: Order;
// Per boundary id: the rest position relative to its moving object's reference point, and in w
// the object's slot + 1 (0: fixed); the moving objects' poses at this stage's time (motion.wgsl).
@group(0) @binding(9) var<storage, read> rest_local: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read> poses: array<MovingPose>;

const DET_LIMIT: f32 = 1e-3;
const COND_LIMIT: f32 = 50.0;
const SHEPARD_LIMIT: f32 = 0.1;

fn shift(x: f32, c: u32, dim: u32) -> i32 {
    let k = i32(clamp(floor(x / P.cs), -1.0e6, 1.0e6));
    return clamp(i32(c) + k, 0, i32(dim) - 1) - i32(c);
}

var<private> s: array<f32, 20>;
var<private> m: array<array<f32, 8>, 4>;
var<private> u: array<f32, 4>;

// Solve the sub-system on rows/columns idx (n = 3 or 4): u (full layout), det, ‖A‖∞‖A⁻¹‖∞;
// false when singular.
fn solve(a: array<array<f32, 4>, 4>, b: array<f32, 4>, idx: array<u32, 4>, n: u32) -> vec3<f32> {
    for (var i = 0u; i < 4u; i = i + 1u) {
        for (var j = 0u; j < 8u; j = j + 1u) {
            m[i][j] = 0.0;
        }
        u[i] = 0.0;
    }
    for (var i = 0u; i < n; i = i + 1u) {
        for (var j = 0u; j < n; j = j + 1u) {
            m[i][j] = a[idx[i]][idx[j]];
        }
        m[i][n + i] = 1.0;
    }
    var norm_a = 0.0;
    for (var i = 0u; i < n; i = i + 1u) {
        var row = 0.0;
        for (var j = 0u; j < n; j = j + 1u) {
            row = row + abs(m[i][j]);
        }
        norm_a = max(norm_a, row);
    }
    var det = 1.0;
    for (var col = 0u; col < n; col = col + 1u) {
        var piv = col;
        for (var r = col + 1u; r < n; r = r + 1u) {
            if (abs(m[r][col]) > abs(m[piv][col])) {
                piv = r;
            }
        }
        if (m[piv][col] == 0.0) {
            return vec3<f32>(0.0, 0.0, 0.0);
        }
        if (piv != col) {
            let t = m[piv];
            m[piv] = m[col];
            m[col] = t;
            det = -det;
        }
        let d = m[col][col];
        det = det * d;
        for (var j = 0u; j < 2u * n; j = j + 1u) {
            m[col][j] = m[col][j] / d;
        }
        for (var r = 0u; r < n; r = r + 1u) {
            if (r != col) {
                let f = m[r][col];
                if (f != 0.0) {
                    for (var j = 0u; j < 2u * n; j = j + 1u) {
                        m[r][j] = m[r][j] - f * m[col][j];
                    }
                }
            }
        }
    }
    var norm_inv = 0.0;
    for (var i = 0u; i < n; i = i + 1u) {
        var row = 0.0;
        for (var j = 0u; j < n; j = j + 1u) {
            row = row + abs(m[i][n + j]);
        }
        norm_inv = max(norm_inv, row);
    }
    for (var i = 0u; i < n; i = i + 1u) {
        var acc = 0.0;
        for (var j = 0u; j < n; j = j + 1u) {
            acc = acc + m[i][n + j] * b[idx[j]];
        }
        u[idx[i]] = acc;
    }
    return vec3<f32>(1.0, det, norm_a * norm_inv);
}

// Tait density from pressure, ρ0 (1 + p/B)^(1/γ).
fn density_of(p: f32) -> f32 {
    return P.rho0 * pow(1.0 + p / P.tait_b, 1.0 / P.gamma);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) {
        return;
    }
    var b = i;
    if (O.direct == 0u) {
        b = perm[i];
    }
    let idb = idcode[b];
    let code = code_of(idb);
    let floating = code == CODE_FLOAT_MDBC;
    if (is_removed(idb) || (code != CODE_MDBC && code != CODE_OFF && !floating)) {
        return;
    }
    let id = idb & 0x0fffffffu;
    let gv0 = wall[2u * id];
    var gvec = gv0.xyz;
    var nrm = wall[2u * id + 1u].xyz;
    let slip = u32(gv0.w);
    var wall_v = vec3<f32>(0.0);
    var wall_a = vec3<f32>(0.0);
    if (id < arrayLength(&rest_local)) {
        let rl = rest_local[id];
        let mslot = u32(rl.w);
        if (mslot > 0u) {
            let q = poses[mslot - 1u];
            let turn = pose_turn(q);
            gvec = gvec * turn;
            nrm = nrm * turn;
            let r = q.arm_ref.xyz + rl.xyz * turn;
            wall_v = pose_velocity(q, r);
            wall_a = q.acc.xyz + cross(q.alpha.xyz, r) + cross(q.omega.xyz, cross(q.omega.xyz, r));
        }
    }
    let c = cell_coords(cell[b], P);
    // Fluid in the cells around b?
    var fluid_near = false;
    for (var dz = lo(c.z); dz <= hi(c.z, P.dimz); dz = dz + 1) {
        for (var dy = lo(c.y); dy <= hi(c.y, P.dimy); dy = dy + 1) {
            for (var dx = lo(c.x); dx <= hi(c.x, P.dimx); dx = dx + 1) {
                let nb = cell_index(vec3<u32>(vec3<i32>(c) + vec3<i32>(dx, dy, dz)), P);
                if (bins[2u * nb + 1u] > bins[2u * nb]) {
                    fluid_near = true;
                }
            }
        }
    }
    let pb = pos[b];
    var rho = P.rho0;
    var v = wall_v;
    var on = slip == 0u;
    let no_normal = nrm.x == 0.0 && nrm.y == 0.0 && nrm.z == 0.0;
    if (fluid_near) {
        // The ghost node, relative to the corner of its own cell.
        let q = pb.xyz + gvec;
        let d = vec3<i32>(shift(q.x, c.x, P.dimx), shift(q.y, c.y, P.dimy), shift(q.z, c.z, P.dimz));
        let point = vec3<f32>(q.x - f32(d.x) * P.cs, q.y - f32(d.y) * P.cs, q.z - f32(d.z) * P.cs);
        let cg = vec3<u32>(vec3<i32>(c) + d);
        for (var k = 0u; k < 20u; k = k + 1u) {
            s[k] = 0.0;
        }
        let mass = P.mass;
        for (var dz = lo(cg.z); dz <= hi(cg.z, P.dimz); dz = dz + 1) {
            for (var dy = lo(cg.y); dy <= hi(cg.y, P.dimy); dy = dy + 1) {
                for (var dx = lo(cg.x); dx <= hi(cg.x, P.dimx); dx = dx + 1) {
                    let nb = cell_index(vec3<u32>(vec3<i32>(cg) + vec3<i32>(dx, dy, dz)), P);
                    let t = vec3<f32>(f32(dx) * P.cs, f32(dy) * P.cs, f32(dz) * P.cs);
                    let end = bins[2u * nb + 1u];
                    for (var fi = bins[2u * nb]; fi < end; fi = fi + 1u) {
                        var f = fi;
                        if (O.direct == 0u) {
                            f = perm[fi];
                        }
                        let pf = pos[f];
                        let rx = point.x - (pf.x + t.x);
                        let ry = point.y - (pf.y + t.y);
                        let rz = point.z - (pf.z + t.z);
                        let r2 = rx * rx + ry * ry + rz * rz;
                        if (!(r2 < P.support2)) {
                            continue;
                        }
                        let vf3 = vel[f].xyz;
                        let r = sqrt(r2);
                        let w = kernel_w(r, P);
                        let fr = grad_factor(r, P);
                        let vol = mass / pf.w;
                        let vw = vol * w;
                        let vfr = vol * fr;
                        let mf = mass * fr;
                        let gx = vfr * rx;
                        let gy = vfr * ry;
                        let gz = vfr * rz;
                        s[0] += mass * w;
                        s[1] += mf * rx;
                        s[2] += mf * ry;
                        s[3] += mf * rz;
                        s[4] += vw;
                        s[5] += vw * rx;
                        s[6] += vw * ry;
                        s[7] += vw * rz;
                        s[8] += gx;
                        s[9] += gy;
                        s[10] += gz;
                        s[11] += gx * rx;
                        s[12] += gx * ry;
                        s[13] += gx * rz;
                        s[14] += gy * ry;
                        s[15] += gy * rz;
                        s[16] += gz * rz;
                        s[17] += vw * vf3.x;
                        s[18] += vw * vf3.y;
                        s[19] += vw * vf3.z;
                    }
                }
            }
        }
        let vwsum = s[4];
        if (vwsum <= 0.0 || no_normal) {
            on = slip == 0u && !no_normal;
        } else {
            var a: array<array<f32, 4>, 4>;
            a[0][0] = s[4];
            a[0][1] = -s[5];
            a[0][2] = -s[6];
            a[0][3] = -s[7];
            a[1][0] = s[8];
            a[2][0] = s[9];
            a[3][0] = s[10];
            a[1][1] = -s[11];
            a[1][2] = -s[12];
            a[1][3] = -s[13];
            a[2][1] = -s[12];
            a[2][2] = -s[14];
            a[2][3] = -s[15];
            a[3][1] = -s[13];
            a[3][2] = -s[15];
            a[3][3] = -s[16];
            let bv = array<f32, 4>(s[0], s[1], s[2], s[3]);
            var idx = array<u32, 4>(0u, 1u, 2u, 3u);
            var n = 4u;
            if (P.two_d != 0u) {
                idx = array<u32, 4>(0u, 1u, 3u, 0u);
                n = 3u;
            }
            let sol = solve(a, bv, idx, n);
            let solved = sol.x > 0.5;
            let det = sol.y;
            let cond = sol.z;
            let shepard = s[0] / vwsum;
            let tp = -gvec;
            on = true;
            if (slip == 0u) {
                if (solved && abs(det) >= DET_LIMIT) {
                    rho = u[0] + u[1] * tp.x + u[2] * tp.y + u[3] * tp.z;
                } else {
                    rho = shepard;
                }
            } else {
                var rho_g = max(shepard, P.rho0);
                if (solved && vwsum >= SHEPARD_LIMIT && abs(det) >= DET_LIMIT && cond * P.dp * P.dp <= COND_LIMIT) {
                    rho_g = u[0];
                }
                let force_n = (P.gx - wall_a.x) * nrm.x + (P.gy - wall_a.y) * nrm.y + (P.gz - wall_a.z) * nrm.z;
                let dist_n = tp.x * nrm.x + tp.y * nrm.y + tp.z * nrm.z;
                let p_b = pressure(rho_g, P) + P.rho0 * force_n * dist_n;
                rho = density_of(p_b);
                let vg = vec3<f32>(s[17], s[18], s[19]) / vwsum;
                if (slip == 1u) {
                    v = 2.0 * wall_v - vg;
                } else {
                    let dn = dot(wall_v - vg, nrm);
                    v = vg + 2.0 * dn * nrm;
                }
            }
        }
        rho = clamp(rho, P.rho0, P.rho_max);
    }
    pos[b] = vec4<f32>(pb.xyz, rho);
    vel[b] = vec4<f32>(v, pressure(rho, P) * (1.0 / rho));
    var new_code = select(CODE_OFF, CODE_MDBC, on);
    if (floating) {
        new_code = CODE_FLOAT_MDBC;
    }
    idcode[b] = (idb & 0x8fffffffu) | (new_code << 28u);
}
