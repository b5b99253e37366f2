//! The speed–accuracy study: one case at several particle spacings, each run's gauge series
//! compared with the finest run's (where no reference data exist, the finest run stands for the
//! exact solution, and Richardson extrapolation of the gauge's peak estimates the limit), beside
//! the cost of each run — so that a user can pick a dp for an error budget.

use crate::case::{Case, CaseError, GaugeKind};
use crate::run::sample_gauges;
use sph_core::SimError;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error("the run at dp = {dp} m stopped: {source}")]
    Simulation { dp: f64, source: SimError },
    #[error("{0}")]
    Setup(String),
}

/// One resolution of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceRow {
    /// m.
    pub dp: f64,
    pub particles: usize,
    pub steps: u64,
    /// s.
    pub wall_s: f64,
    pub particle_steps: u64,
    /// RMS of (this run − the finest) over the finest run's samples, divided by the finest
    /// series' range or its mean magnitude, whichever is larger; 0 for the finest itself.
    pub error: f64,
    /// Largest value of the gauge series (its unit).
    pub peak: f64,
}

/// The study's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Convergence {
    pub gauge: String,
    /// What the series is, with its unit.
    pub quantity: &'static str,
    /// Coarsest first.
    pub rows: Vec<ConvergenceRow>,
    /// ln(e1/e2)/ln(dp1/dp2) from the two coarsest errors (NaN with fewer than three runs).
    pub observed_order: f64,
    /// Richardson extrapolation of the peak from the three finest runs (NaN where the peaks do
    /// not converge monotonically or the ratio of spacings varies).
    pub peak_extrapolated: f64,
}

/// The series a gauge kind is judged by: (column in its sample row, description).
fn column(kind: &GaugeKind) -> (usize, &'static str) {
    match kind {
        GaugeKind::Depth(_) => (1, "depth [m]"),
        GaugeKind::Point { .. } => (0, "pressure [Pa]"),
        GaugeKind::Force { .. } => (0, "F_x [N (N/m in 2D)]"),
    }
}

/// Run `base` at each of `dps` (any order; run coarsest first) and compare `gauge` (default: the
/// case's first gauge). `progress` is told about each run as it starts.
pub fn convergence(base: &Case, dps: &[f64], gauge: Option<&str>, progress: &mut dyn FnMut(f64)) -> Result<Convergence, StudyError> {
    if dps.len() < 2 {
        return Err(StudyError::Setup("a convergence study needs at least two values of dp".into()));
    }
    let mut dps = dps.to_vec();
    dps.sort_by(|a, b| b.total_cmp(a));
    let mut runs = Vec::new();
    let mut name = String::new();
    let mut quantity = "";
    for &dp in &dps {
        progress(dp);
        let mut case = base.clone();
        case.set_dp(dp, "the convergence study")?;
        let built = case.build()?;
        let gi = match gauge {
            Some(g) => built.gauges.iter().position(|x| x.name == g).ok_or_else(|| StudyError::Setup(format!("the case has no gauge named '{g}'")))?,
            None if built.gauges.is_empty() => return Err(StudyError::Setup("the case has no gauges to compare".into())),
            None => 0,
        };
        let (col, q) = column(&built.gauges[gi].kind);
        name = built.gauges[gi].name.clone();
        quantity = q;
        let gauges = built.gauges.clone();
        let mut sim = built.simulation;
        let particles = sim.particles().len();
        let start = Instant::now();
        let err = |source| StudyError::Simulation { dp, source };
        let mut series = Vec::new();
        let mut next = 0.0;
        sim.refresh().map_err(err)?;
        while sim.time() < built.t_end - 1e-12 * built.t_end {
            if sim.time() >= next {
                sim.refresh().map_err(err)?;
                series.push((sim.time(), sample_gauges(&sim, &gauges)[gi][col]));
                next = ((sim.time() / built.gauge_interval).floor() + 1.0) * built.gauge_interval;
            }
            sim.step().map_err(err)?;
        }
        let wall_s = start.elapsed().as_secs_f64();
        let st = sim.stats();
        runs.push((ConvergenceRow { dp, particles, steps: st.steps, wall_s, particle_steps: st.particle_steps, error: 0.0, peak: 0.0 }, series));
    }
    let finest = runs.last().expect("two runs").1.clone();
    let (lo, hi) = finest.iter().filter(|s| s.1.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |a, s| (a.0.min(s.1), a.1.max(s.1)));
    // The scale errors are measured against: the finest series' range, or its mean magnitude
    // where that is larger (a nearly constant series, such as the pressure in a still tank).
    let finite: Vec<f64> = finest.iter().map(|s| s.1).filter(|v| v.is_finite()).collect();
    let mean_abs = finite.iter().map(|v| v.abs()).sum::<f64>() / finite.len().max(1) as f64;
    let range = (hi - lo).max(mean_abs).max(f64::MIN_POSITIVE);
    let interp = |s: &[(f64, f64)], t: f64| -> f64 {
        match s.iter().position(|p| p.0 >= t) {
            Some(0) => s[0].1,
            Some(k) => {
                let (a, b) = (s[k - 1], s[k]);
                a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0).max(1e-300)
            }
            None => s.last().map_or(f64::NAN, |p| p.1),
        }
    };
    let mut rows = Vec::new();
    for (mut row, series) in runs {
        let d: Vec<f64> = finest.iter().map(|&(t, v)| interp(&series, t) - v).filter(|x| x.is_finite()).collect();
        row.error = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt() / range;
        row.peak = series.iter().map(|s| s.1).filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        rows.push(row);
    }
    let n = rows.len();
    let observed_order = if n >= 3 { (rows[0].error / rows[1].error).ln() / (rows[0].dp / rows[1].dp).ln() } else { f64::NAN };
    let peak_extrapolated = if n >= 3 {
        let (f1, f2, f3) = (rows[n - 3].peak, rows[n - 2].peak, rows[n - 1].peak);
        let (r1, r2) = (rows[n - 3].dp / rows[n - 2].dp, rows[n - 2].dp / rows[n - 1].dp);
        let q = (f1 - f2) / (f2 - f3);
        if (r1 - r2).abs() < 1e-6 * r1 && q > 1.0 {
            let p = q.ln() / r2.ln();
            f3 + (f3 - f2) / (r2.powf(p) - 1.0)
        } else {
            f64::NAN
        }
    } else {
        f64::NAN
    };
    Ok(Convergence { gauge: name, quantity, rows, observed_order, peak_extrapolated })
}

impl Convergence {
    /// The table as markdown.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "Gauge `{}`, {}; error = RMS(run − finest) / max(range, mean |value|) of the finest run.\n\n| dp [m] | particles | steps | wall time [s] | particle-steps | error | peak |\n|---|---|---|---|---|---|---|\n",
            self.gauge, self.quantity
        );
        for r in &self.rows {
            s.push_str(&format!("| {} | {} | {} | {:.1} | {:.3e} | {:.4} | {:.5} |\n", r.dp, r.particles, r.steps, r.wall_s, r.particle_steps as f64, r.error, r.peak));
        }
        s.push_str(&format!("\nobserved order of convergence {:.2}; peak extrapolated (Richardson) {:.5}\n", self.observed_order, self.peak_extrapolated));
        s
    }

    /// The table as CSV.
    pub fn csv(&self) -> String {
        let mut s = String::from("dp_m,particles,steps,wall_s,particle_steps,error,peak\n");
        for r in &self.rows {
            s.push_str(&format!("{},{},{},{},{},{},{}\n", r.dp, r.particles, r.steps, r.wall_s, r.particle_steps, r.error, r.peak));
        }
        s
    }
}
