//! One quantity measured on a running simulation, as a study compares it: a gauge's series, the
//! surge front, or a floating body's position ([`MeasureSpec`] resolved on a built case).

use crate::case::{BuiltCase, GaugeDef, GaugeKind, MeasureSpec};
use crate::run::sample_gauges;
use sph_core::{ParticleKind, Simulation};

/// A measure resolved on one built case (indices into its gauges or objects).
#[derive(Clone, Debug)]
pub struct Measure {
    what: What,
    /// What the value is, with its unit.
    pub quantity: String,
}

#[derive(Clone, Debug)]
enum What {
    Front { half_dp: f64 },
    Gauge { gauges: Vec<GaugeDef>, index: usize, column: usize },
    Body { object: usize, axis: usize },
}

impl Measure {
    /// `spec` on `built`; an error says why the case cannot give it.
    pub fn resolve(spec: &MeasureSpec, built: &BuiltCase) -> Result<Measure, String> {
        let sim = &built.simulation;
        match spec {
            MeasureSpec::FrontX => Ok(Measure { what: What::Front { half_dp: 0.5 * sim.params().dp }, quantity: "front x [m]".into() }),
            MeasureSpec::Gauge(name) => {
                let index = built.gauges.iter().position(|g| &g.name == name).ok_or_else(|| format!("the case has no gauge named '{name}'"))?;
                let (column, quantity) = match &built.gauges[index].kind {
                    GaugeKind::Depth(_) => (1, "depth [m]"),
                    GaugeKind::Point { .. } => (0, "pressure [Pa]"),
                    GaugeKind::Force { .. } => (0, "F_x [N (N/m in 2D)]"),
                };
                Ok(Measure { what: What::Gauge { gauges: built.gauges.clone(), index, column }, quantity: quantity.into() })
            }
            MeasureSpec::Body { name, axis } => {
                let object = sim
                    .objects()
                    .iter()
                    .position(|o| &o.name == name && o.kind == ParticleKind::Floating)
                    .ok_or_else(|| format!("the case has no floating body named '{name}'"))?;
                Ok(Measure { what: What::Body { object, axis: *axis }, quantity: format!("{name} centre {} [m]", ["x", "y", "z"][*axis]) })
            }
        }
    }

    /// The value now. Gauges need [`Simulation::refresh`] first.
    pub fn sample(&self, sim: &Simulation) -> f64 {
        match &self.what {
            What::Front { half_dp } => {
                let p = sim.particles();
                (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid).map(|i| p.pos.x[i]).fold(f64::NAN, f64::max) + half_dp
            }
            What::Gauge { gauges, index, column } => sample_gauges(sim, gauges)[*index][*column],
            What::Body { object, axis } => {
                let pose = &sim.poses()[*object];
                pose.centre[*axis] + pose.offset[*axis]
            }
        }
    }
}
