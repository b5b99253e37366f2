//! `trim = "auto"` on a fluid block: model only the reservoir length that wave causality needs
//! for the simulated time.
//!
//! The block is a reservoir released at its downstream face (max x). Its upstream end matters to
//! the flow downstream only through the rarefaction the release sends upstream, which reflects
//! off the back wall and comes back. In the shallow-water picture (Ritter 1892; Stoker 1957,
//! ch. 10.6) the rarefaction head runs upstream at c0 = √(g·H) into still water of depth H, and
//! no signal runs downstream faster than u + c ≤ 2c0 (in the centred fan u + 2c = 2c0, and neither
//! u nor c grows past that afterwards). With the back wall at a distance L upstream of the release
//! and the most upstream place that is measured (a depth or point gauge) at a distance s ≥ 0
//! upstream of it, the reflection cannot reach that place before
//!     t = L/c0 + (L − s)/(2c0),
//! so L ≥ (2·c0·t_end + s)/3 keeps everything measured, and everything downstream, the same as
//! with an infinitely long reservoir until t_end. The trim takes 1.2 times that (SPH's waves are
//! no faster than √(g·H), but the release is not instantaneous at x = max exactly, and the
//! dispersion of a deep reservoir is not modelled) plus four smoothing lengths of wall support.
//!
//! The upstream end moves: the block's min x, and every wall, obstacle or domain bound that sat at
//! the old upstream end (the reservoir's back wall and the flume's floor and sides) move with it.
//! A block already shorter than the need is left as it is. `docs/stolle2018.md` compares, on the
//! 2D flume, the trimmed and the full 21.55 m reservoir: gauges and impact.

use super::schema::{CaseFile, Trim};

/// Safety factor on the causality length.
pub const SAFETY: f64 = 1.2;

/// What trimming did to one fluid block.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimReport {
    pub block: String,
    /// Reservoir length along x before and after, m.
    pub length_before: f64,
    pub length_after: f64,
    /// The causality length (before the safety factor and margin), m.
    pub needed: f64,
    /// Fluid particles saved (the removed volume over dp³, or dp² in 2D).
    pub fluid_particles_saved: f64,
}

/// The reservoir length (m) causality needs: `depth` H (m), gravity g (m/s²), `t_end` (s), and
/// the most upstream measured place `s` (m) upstream of the release.
pub fn needed_length(depth: f64, g: f64, t_end: f64, s: f64) -> f64 {
    let c0 = (g * depth).sqrt();
    (2.0 * c0 * t_end + s.max(0.0)) / 3.0
}

/// `file` with every `trim = "auto"` (or a length) applied, and what was done.
pub fn apply(file: &CaseFile, h: f64) -> (CaseFile, Vec<TrimReport>) {
    let mut out = file.clone();
    let mut reports = Vec::new();
    let g = file.constants.gravity.iter().map(|v| v * v).sum::<f64>().sqrt();
    for (i, b) in file.fluid.iter().enumerate() {
        let Some(trim) = b.trim else { continue };
        let release = b.max[0];
        let length_before = b.max[0] - b.min[0];
        let depth = b.max[2] - b.min[2];
        // The most upstream measured place within the reservoir.
        let upstream = file
            .gauges
            .depth
            .iter()
            .map(|d| d.x)
            .chain(file.gauges.point.iter().filter(|p| p.attached_to.is_none()).map(|p| p.position[0]))
            .filter(|&x| x < release && x >= b.min[0])
            .fold(release, f64::min);
        let needed = needed_length(depth, g, file.time.t_end, release - upstream);
        let wanted = match trim {
            Trim::Auto => SAFETY * needed + 4.0 * h,
            Trim::Length(l) => l,
        };
        if wanted >= length_before {
            reports.push(TrimReport { block: b.name.clone(), length_before, length_after: length_before, needed, fluid_particles_saved: 0.0 });
            continue;
        }
        let (old, new) = (b.min[0], release - wanted);
        let tol = 0.5 * file.dp;
        let moved = |x: &mut f64| {
            if (*x - old).abs() <= tol {
                *x = new;
            }
        };
        out.fluid[i].min[0] = new;
        for w in &mut out.wall {
            moved(&mut w.min[0]);
        }
        for o in &mut out.obstacle {
            moved(&mut o.min[0]);
        }
        if let Some(d) = &mut out.domain {
            // The domain keeps its margin upstream of the reservoir's back wall.
            let margin = old - d.min[0];
            if margin >= 0.0 && margin < 0.25 * length_before {
                d.min[0] = new - margin;
            }
        }
        let section = if file.dimensions == 2 { depth / file.dp.powi(2) } else { depth * (b.max[1] - b.min[1]) / file.dp.powi(3) };
        reports.push(TrimReport {
            block: b.name.clone(),
            length_before,
            length_after: wanted,
            needed,
            fluid_particles_saved: (length_before - wanted) * section,
        });
    }
    (out, reports)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    const CASE: &str = r#"
name = "trim"
dimensions = 2
dp = 0.02
[domain]
min = [-21.75, 0.0, -0.1]
max = [8.6, 0.0, 1.0]
[constants]
c0 = 48.1
[time]
t_end = 3.0
[[fluid]]
name = "reservoir"
min = [-21.55, 0.0, 0.0]
max = [-0.04, 0.0, 0.4]
trim = "auto"
[[wall]]
name = "flume"
min = [-21.55, 0.0, 0.0]
max = [8.45, 0.0, 0.8]
faces = ["bottom", "left"]
[[obstacle]]
name = "structure"
min = [7.03, 0.0, 0.0]
max = [7.23, 0.0, 0.8]
[[gauges.depth]]
name = "WG1"
x = -0.1
bottom = 0.0
"#;

    #[test]
    fn the_causality_length_of_the_stolle_reservoir() {
        // c0 = √(9.81·0.4) = 1.9809 m/s; (2·1.9809·3 + 0.06)/3 = 3.9818 m.
        let l = needed_length(0.4, 9.81, 3.0, 0.06);
        assert!((l - 3.9818).abs() < 1e-3, "{l}");
    }

    #[test]
    fn auto_moves_the_reservoir_its_back_wall_and_the_domain_and_nothing_else() {
        let case = Case::from_text(CASE, "test").unwrap();
        let h = sph_core::Params::new(case.settings()).h;
        let (f, r) = apply(&case.file, h);
        let want = SAFETY * needed_length(0.4, 9.81, 3.0, 0.06) + 4.0 * h;
        assert!((r[0].length_after - want).abs() < 1e-12 && r[0].length_before > 21.0);
        assert!((f.fluid[0].min[0] - (-0.04 - want)).abs() < 1e-12);
        assert_eq!(f.wall[0].min[0], f.fluid[0].min[0], "the flume's upstream end follows");
        assert_eq!(f.wall[0].max, case.file.wall[0].max);
        assert_eq!(f.obstacle[0], case.file.obstacle[0]);
        assert!((f.domain.as_ref().unwrap().min[0] - (f.fluid[0].min[0] - 0.2)).abs() < 1e-9);
        // The built case is the trimmed one, about a quarter of the fluid.
        let built = case.build().unwrap();
        let fluid = built.objects.iter().find(|o| o.name == "reservoir").unwrap();
        assert!(fluid.min[0] > -5.1 && fluid.min[0] < -4.5, "{:?}", fluid.min);
        // A longer t_end needs more: 20 s would need more than the 21.5 m there are.
        let mut long = case.clone();
        long.set_t_end(20.0, "test").unwrap();
        let r = long.reservoir_trims();
        assert_eq!(r[0].length_after, r[0].length_before);
    }

    #[test]
    fn a_given_length_is_kept_and_a_bad_one_refused() {
        let case = Case::from_text(&CASE.replace("trim = \"auto\"", "trim = 2.5"), "test").unwrap();
        assert!((case.reservoir_trims()[0].length_after - 2.5).abs() < 1e-12);
        let e = Case::from_text(&CASE.replace("trim = \"auto\"", "trim = -1.0"), "test").unwrap_err().to_string();
        assert!(e.contains("trim") && e.contains("length > 0"), "{e}");
        let e = Case::from_text(&CASE.replace("trim = \"auto\"", "trim = \"half\""), "test").unwrap_err().to_string();
        assert!(e.contains("\"auto\" or a length"), "{e}");
    }
}
