// The fused interaction pass (sph-core interaction.rs): for each particle, for each neighbour
// within 2h in its own and the adjacent cells, continuity (Monaghan 1992; Domínguez et al. 2022,
// eq. 8), density diffusion (Molteni & Colagrossi 2009, eq. 8, or Fourtakas et al. 2019, §3.2),
// the pressure term of the momentum equation (Domínguez et al. 2022, eq. 5), Monaghan (1992)
// artificial viscosity (eq. 6) and the viscous time-step term, gathered per particle (no writes
// to neighbours). Fluid particles sum over every neighbour but switched-off mDBC particles; DBC
// particles sum continuity over fluid neighbours only (Crespo et al. 2007) and get no
// acceleration; mDBC particles are skipped (the mDBC pass sets their density). A floating body's
// particle sums continuity and the pressure and viscous forces (α of the fluid) of its fluid
// neighbours — the exact reaction of what they feel from it; fluid sees it with α of the fluid
// and without diffusion (sph-core FloatingPass).
//
// Under laminar + SPS (P.viscosity == 1) the Monaghan term gives way to the laminar viscosity
// (Lo & Shao 2002) and the SPS stress of sps_stress.wgsl (Dalrymple & Rogers 2006), as sph-core's
// FluidPass and FloatingPass do: 4ν·boundary factor against walls, τ_b of fluid neighbours only
// against a body.
//
// Particles are visited in sorted order i; their data are at slot i after a reorder (first
// stage), at slot perm[i] between the symplectic stages (the sort's permutation). Rates are
// written at the slot.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> bins: array<u32>;
@group(0) @binding(2) var<storage, read> perm: array<u32>;
// Cell-relative position (m) and density (kg/m³).
@group(0) @binding(3) var<storage, read> pos: array<vec4<f32>>;
// Velocity (m/s) and P/ρ (m²/s²).
@group(0) @binding(4) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> cell: array<u32>;
@group(0) @binding(6) var<storage, read> idcode: array<u32>;
// dv/dt without gravity (m/s²) and dρ/dt (kg/(m³·s)).
@group(0) @binding(7) var<storage, read_write> ace: array<vec4<f32>>;
// max_b max(0, v_ab·r_ab)/(r² + η²), 1/s.
@group(0) @binding(8) var<storage, read_write> visc: array<f32>;

struct Order {
    // 1: the data are in sorted order (after a reorder), perm is not read.
    direct: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(9) var<uniform> O: Order;
// τ/ρ² under laminar + SPS, two vec4 per slot (sps_stress.wgsl); not read otherwise.
@group(0) @binding(10) var<storage, read> tau: array<vec4<f32>>;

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
    let code_a = code_of(ida);
    if (is_removed(ida) || (code_a != CODE_FLUID && code_a != CODE_DBC && code_a != CODE_FLOAT && code_a != CODE_FLOAT_MDBC)) {
        ace[a] = vec4<f32>(0.0);
        visc[a] = 0.0;
        return;
    }
    let fluid = code_a == CODE_FLUID;
    let floating = code_a == CODE_FLOAT || code_a == CODE_FLOAT_MDBC;
    let pa = pos[a];
    let va = vel[a];
    let rho_a = pa.w;
    let inv_ra = 1.0 / rho_a;
    let pr_a = va.w;
    let m = P.mass;
    let c = cell_coords(cell[a], P);
    let cs = P.cs;
    var sx = 0.0;
    var sy = 0.0;
    var sz = 0.0;
    var cont = 0.0;
    var ddt = 0.0;
    var vmax = 0.0;
    var near_dbc = false;
    let flip_visc = (P.debug & 1u) != 0u;
    let laminar = P.viscosity == 1u;
    var ta0 = vec4<f32>(0.0);
    var ta1 = vec2<f32>(0.0);
    if (laminar && fluid) {
        ta0 = tau[2u * a];
        ta1 = tau[2u * a + 1u].xy;
    }
    for (var dz = lo(c.z); dz <= hi(c.z, P.dimz); dz = dz + 1) {
        for (var dy = lo(c.y); dy <= hi(c.y, P.dimy); dy = dy + 1) {
            let row = cell_index(vec3<u32>(0u, u32(i32(c.y) + dy), u32(i32(c.z) + dz)), P);
            for (var dx = lo(c.x); dx <= hi(c.x, P.dimx); dx = dx + 1) {
                let nb = u32(i32(row) + i32(c.x) + dx);
                let start = bins[2u * nb];
                let fluid_end = bins[2u * nb + 1u];
                let end = select(fluid_end, bins[2u * nb + 2u], fluid);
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
                    let vb = vel[b];
                    let rho_b = pb.w;
                    let inv_rb = 1.0 / rho_b;
                    let dv_r = (va.x - vb.x) * rx + (va.y - vb.y) * ry + (va.z - vb.z) * rz;
                    let inv_r2e = 1.0 / (r2 + P.eta2);
                    if (!fluid) {
                        // DBC wall: continuity from fluid neighbours (Crespo et al. 2007).
                        let f = grad_factor(sqrt(r2), P);
                        cont = cont + m * inv_rb * f * dv_r;
                        vmax = max(vmax, max(dv_r, 0.0) * inv_r2e);
                        if (floating && laminar) {
                            // A body particle has no SPS stress of its own; its fluid
                            // neighbour's counts.
                            let pf = m * (pr_a * inv_rb + vb.w * inv_ra);
                            let w = -pf * f;
                            let v = laminar_sps_pair(P.nu4, m, f, vec3<f32>(rx, ry, rz), r2, inv_r2e, rho_a, rho_b, va.xyz - vb.xyz, tau[2u * b], tau[2u * b + 1u].xy);
                            sx = sx + (w * rx + v.x);
                            sy = sy + (w * ry + v.y);
                            sz = sz + (w * rz + v.z);
                        } else if (floating) {
                            let pf = m * (pr_a * inv_rb + vb.w * inv_ra);
                            var vf = 0.0;
                            if (dv_r < 0.0) {
                                vf = -m * 2.0 * P.alpha_c0_h * dv_r * inv_r2e / (rho_a + rho_b);
                            }
                            let w = -(pf + vf) * f;
                            sx = sx + w * rx;
                            sy = sy + w * ry;
                            sz = sz + w * rz;
                        }
                        continue;
                    }
                    let wc = code_of(idcode[b]);
                    let is_b = select(0.0, 1.0, wc == CODE_MDBC || wc == CODE_DBC);
                    let on = select(1.0, 0.0, wc == CODE_OFF);
                    let f = on * grad_factor(sqrt(r2), P);
                    let vol_b = m * inv_rb;
                    // Continuity: V_b v_ab·∇_aW_ab.
                    cont = cont + vol_b * f * dv_r;
                    // Pressure: m_b (P_a/ρ_a · 1/ρ_b + P_b/ρ_b · 1/ρ_a).
                    let pf = m * (pr_a * inv_rb + vb.w * inv_ra);
                    if (laminar) {
                        // Laminar viscosity (4ν·boundary factor against walls) and the SPS
                        // stresses τ_a/ρ_a² + τ_b/ρ_b² (zero for all but fluid particles).
                        let nu4 = P.nu4 + is_b * (P.nu4_bound - P.nu4);
                        let t0 = ta0 + tau[2u * b];
                        let t1 = ta1 + tau[2u * b + 1u].xy;
                        let v = laminar_sps_pair(nu4, m, f, vec3<f32>(rx, ry, rz), r2, inv_r2e, rho_a, rho_b, va.xyz - vb.xyz, t0, t1);
                        let w = -pf * f;
                        sx = sx + (w * rx + v.x);
                        sy = sy + (w * ry + v.y);
                        sz = sz + (w * rz + v.z);
                    } else {
                        let alpha = P.alpha_c0_h + is_b * (P.alpha_c0_h_bound - P.alpha_c0_h);
                        // Monaghan viscosity, approaching pairs only: m_b Π_ab.
                        var vf = 0.0;
                        if (dv_r < 0.0) {
                            vf = -m * 2.0 * alpha * dv_r * inv_r2e / (rho_a + rho_b);
                            if (flip_visc) {
                                vf = -vf;
                            }
                        }
                        let w = -(pf + vf) * f;
                        sx = sx + w * rx;
                        sy = sy + w * ry;
                        sz = sz + w * rz;
                    }
                    vmax = max(vmax, on * (max(dv_r, 0.0) * inv_r2e));
                    if (wc == CODE_DBC) {
                        near_dbc = true;
                    }
                    // Diffusion with fluid and mDBC wall neighbours (off next to DBC).
                    let diffusing = select(0.0, 1.0, wc == CODE_FLUID || wc == CODE_MDBC);
                    let fr = f * r2 * inv_r2e;
                    if (P.ddt_kind == 1u) {
                        ddt = ddt + diffusing * ((rho_a * inv_rb - 1.0) * m * fr);
                    } else if (P.ddt_kind == 2u) {
                        let gz = -(P.gx * rx + P.gy * ry + P.gz * rz);
                        let rho_h = gz * (P.hc1 + P.hc2 * gz);
                        ddt = ddt + diffusing * (-((rho_b - rho_a) - rho_h) * vol_b * fr);
                    }
                }
            }
        }
    }
    var diffusion = P.ddt_coef * ddt;
    if (near_dbc || (P.debug & 2u) != 0u) {
        diffusion = 0.0;
    }
    if (fluid) {
        ace[a] = vec4<f32>(sx, sy, sz, rho_a * cont + diffusion);
    } else if (floating) {
        ace[a] = vec4<f32>(sx, sy, sz, rho_a * cont);
    } else {
        ace[a] = vec4<f32>(0.0, 0.0, 0.0, rho_a * cont);
    }
    visc[a] = vmax;
}
