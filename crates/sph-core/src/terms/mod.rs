//! Pair terms of the WCSPH equations: small inline functions of one pair, composed by the fused
//! pass in `interaction.rs`. Notation of PHYSICS.md: a is the particle updated, b its neighbour,
//! r_ab = x_a − x_b, v_ab = v_a − v_b, ∇_aW_ab = F(r)·r_ab, V_b = m_b/ρ_b.
pub mod continuity;
pub mod density_diffusion;
pub mod laminar;
pub mod momentum;
pub mod sps;
pub mod viscosity;
