//! A uniform-shear study beside the kinetic theory of Lun et al. (1984):
//! per point (nu, e) the theory's T*, tau/p, p* and collision frequency,
//! the simulation's mean ± s.e. (n), their ratio and whether it lies within
//! the tolerance; figures of each quantity against nu with the theory's
//! curves; a Markdown section for VERIFICATION.md.

use super::collect::{Aggregate, collect};
use super::figures::{Curve, Figure, PlotPoint, write_figures};
use super::plan::{RunRef, Study};
use super::{StudyError, write_file};
use crate::theory::{RadialDistribution, SimpleShear, simple_shear};
use std::fmt::Write as _;
use std::path::Path;

/// One compared quantity: (study metric, label, its theory value).
pub type Quantity = (&'static str, &'static str, fn(&SimpleShear) -> f64);

/// The compared quantities.
pub const QUANTITIES: [Quantity; 4] = [
    ("temperature_star", "T* = T/(d gamma_dot)^2", |t| {
        t.temperature_star
    }),
    ("stress_ratio", "tau/p", |t| t.stress_ratio),
    ("pressure_star", "p* = p/(rho d^2 gamma_dot^2)", |t| {
        t.pressure_star
    }),
    (
        "collision_frequency_star",
        "collisions per sphere / gamma_dot",
        |t| t.collision_frequency_star,
    ),
];

/// One point: theory and simulation of each of [`QUANTITIES`].
#[derive(Clone, Debug, PartialEq)]
pub struct ComparisonRow {
    pub nu: f64,
    pub restitution: f64,
    pub friction: f64,
    pub theory: SimpleShear,
    pub simulation: [Option<Aggregate>; 4],
}

impl ComparisonRow {
    /// `simulation / theory - 1` of quantity `q`.
    pub fn deviation(&self, q: usize) -> Option<f64> {
        let sim = self.simulation[q]?;
        Some(sim.mean / (QUANTITIES[q].2)(&self.theory) - 1.0)
    }
}

/// The theory's rows on a grid of nu and e, without simulation.
pub fn theory_grid(nus: &[f64], es: &[f64], g0: RadialDistribution) -> Vec<ComparisonRow> {
    es.iter()
        .flat_map(|&e| nus.iter().map(move |&nu| (nu, e)))
        .map(|(nu, e)| ComparisonRow {
            nu,
            restitution: e,
            friction: 0.0,
            theory: simple_shear(nu, e, g0),
            simulation: [None; 4],
        })
        .collect()
}

/// The study's points beside the theory (collects the study first).
pub fn study_rows(study: &Study, g0: RadialDistribution) -> Result<Vec<ComparisonRow>, StudyError> {
    let rows = collect(study)?.rows;
    let column = |metric: &str| study.spec.metrics.iter().position(|m| m == metric);
    let columns: Vec<Option<usize>> = QUANTITIES.iter().map(|q| column(q.0)).collect();
    (0..study.points.len())
        .map(|point| {
            let s = study.scenario(RunRef { point, replica: 0 })?;
            let (nu, e) = (s.packing.solids_fraction, s.material.restitution);
            Ok(ComparisonRow {
                nu,
                restitution: e,
                friction: s.material.friction,
                theory: simple_shear(nu, e, g0),
                simulation: std::array::from_fn(|q| {
                    columns[q].and_then(|m| super::collect::point_aggregate(&rows, point, m))
                }),
            })
        })
        .collect()
}

/// A Markdown table of the rows; `tolerance` the allowed |sim/theory - 1|.
pub fn markdown(rows: &[ComparisonRow], g0: RadialDistribution, tolerance: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Theory: Lun, Savage, Jeffrey & Chepurniy (1984), g0 = {}. Simulation: mean ± s.e. (n).\n",
        g0.name()
    );
    let mut head = "| nu | e | mu |".to_string();
    for (_, label, _) in QUANTITIES {
        let _ = write!(head, " {label} theory | sim | sim/theory - 1 |");
    }
    let _ = writeln!(md, "{head}");
    let _ = writeln!(md, "|{}", "---|".repeat(3 + 3 * QUANTITIES.len()));
    for r in rows {
        let _ = write!(md, "| {} | {} | {} |", r.nu, r.restitution, r.friction);
        for (q, (_, _, theory)) in QUANTITIES.iter().enumerate() {
            let sim = r.simulation[q].map_or("—".into(), |a| format_aggregate(&a));
            let dev = r.deviation(q).map_or("—".into(), |d| {
                let mark = if d.abs() <= tolerance {
                    ""
                } else {
                    " **(out)**"
                };
                format!("{:+.1} %{mark}", 100.0 * d)
            });
            let _ = write!(md, " {:.4} | {sim} | {dev} |", theory(&r.theory));
        }
        let _ = writeln!(md);
    }
    md
}

fn format_aggregate(a: &Aggregate) -> String {
    if a.sem.is_finite() {
        format!("{:.4} ± {:.4} ({})", a.mean, a.sem, a.n)
    } else {
        format!("{:.4} ({})", a.mean, a.n)
    }
}

/// CSV of the rows: nu, e, mu, then per quantity theory, mean, sem, n.
pub fn csv(rows: &[ComparisonRow]) -> String {
    let mut out = "nu,restitution,friction".to_string();
    for (name, _, _) in QUANTITIES {
        let _ = write!(out, ",{name}_theory,{name}_mean,{name}_sem,{name}_n");
    }
    out.push('\n');
    for r in rows {
        let _ = write!(out, "{},{},{}", r.nu, r.restitution, r.friction);
        for (q, (_, _, theory)) in QUANTITIES.iter().enumerate() {
            let a = r.simulation[q];
            let _ = write!(
                out,
                ",{},{},{},{}",
                theory(&r.theory),
                a.map_or(f64::NAN, |a| a.mean),
                a.map_or(f64::NAN, |a| a.sem),
                a.map_or(0, |a| a.n)
            );
        }
        out.push('\n');
    }
    out
}

/// Per quantity against nu, two figures: `<q>_vs_theory`, per (e, mu) the
/// simulation's points with ±1 s.e. and the theory's curve (mu = 0; no
/// bars), and `<q>_over_theory`, the ratio simulation / theory with its
/// s.e., where 1 is agreement.
pub fn comparison_figures(rows: &[ComparisonRow]) -> Vec<Figure> {
    let mut groups: Vec<(f64, f64)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.restitution, r.friction)) {
            groups.push((r.restitution, r.friction));
        }
    }
    let mut figures = Vec::new();
    for (q, (name, _, theory)) in QUANTITIES.iter().enumerate() {
        let (mut values, mut ratios) = (Vec::new(), Vec::new());
        for &(e, mu) in &groups {
            let members: Vec<&ComparisonRow> = rows
                .iter()
                .filter(|r| (r.restitution, r.friction) == (e, mu))
                .collect();
            let point = |r: &ComparisonRow, scale: f64| {
                let a = r.simulation[q]?;
                let stats = Aggregate {
                    mean: a.mean / scale,
                    sem: a.sem / scale,
                    min: a.min / scale,
                    max: a.max / scale,
                    n: a.n,
                };
                Some(PlotPoint { x: r.nu, stats })
            };
            let label = format!("simulation e = {e}, mu = {mu}");
            let sim: Vec<PlotPoint> = members.iter().filter_map(|r| point(r, 1.0)).collect();
            let ratio: Vec<PlotPoint> = members
                .iter()
                .filter_map(|r| point(r, theory(&r.theory)))
                .collect();
            if !sim.is_empty() {
                values.push(sorted(label.clone(), sim));
                ratios.push(sorted(label, ratio));
            }
            if mu == 0.0 {
                let th = members
                    .iter()
                    .map(|r| PlotPoint {
                        x: r.nu,
                        stats: exact(theory(&r.theory)),
                    })
                    .collect();
                values.push(sorted(format!("Lun et al. 1984, e = {e}"), th));
            }
        }
        for (suffix, curves) in [("vs_theory", values), ("over_theory", ratios)] {
            figures.push(Figure {
                metric: format!("{name}_{suffix}"),
                x_key: "packing.solids_fraction".into(),
                curves,
            });
        }
    }
    figures
}

fn sorted(label: String, mut points: Vec<PlotPoint>) -> Curve {
    points.sort_by(|a, b| a.x.total_cmp(&b.x));
    Curve { label, points }
}

fn exact(value: f64) -> Aggregate {
    Aggregate {
        mean: value,
        sem: f64::NAN,
        n: 0,
        min: value,
        max: value,
    }
}

/// Writes `<dir>/uniform_shear_theory.csv` and `<dir>/figures/`.
pub fn write_outputs(rows: &[ComparisonRow], dir: &Path) -> Result<(), StudyError> {
    super::create_dir(dir)?;
    write_file(&dir.join("uniform_shear_theory.csv"), &csv(rows))?;
    write_figures(&comparison_figures(rows), &dir.join("figures"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviation_and_table_mark_points_out_of_tolerance() {
        let mut rows = theory_grid(&[0.2], &[0.9], RadialDistribution::CarnahanStarling);
        let t = rows[0].theory.temperature_star;
        rows[0].simulation[0] = Some(Aggregate {
            mean: 1.2 * t,
            sem: 0.01,
            n: 3,
            min: 0.0,
            max: 0.0,
        });
        assert!((rows[0].deviation(0).unwrap() - 0.2).abs() < 1e-12);
        assert_eq!(rows[0].deviation(1), None);
        let md = markdown(&rows, RadialDistribution::CarnahanStarling, 0.15);
        assert!(md.contains("+20.0 % **(out)**"), "{md}");
        assert!(!markdown(&rows, RadialDistribution::CarnahanStarling, 0.25).contains("(out)"));
        let figures = comparison_figures(&rows);
        assert_eq!(figures.len(), 8);
        // T*: the simulation's point and the theory's curve, then their ratio.
        assert_eq!(figures[0].curves.len(), 2);
        assert_eq!(figures[0].curves[1].points[0].stats.mean, t);
        assert_eq!(figures[1].metric, "temperature_star_over_theory");
        assert!((figures[1].curves[0].points[0].stats.mean - 1.2).abs() < 1e-12);
    }
}
