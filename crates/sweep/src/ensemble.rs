//! Ensemble statistics of the runs of one grid point (docs/sweeps.md, "Merged table").
//!
//! For a quantity measured in each of `n` independent runs with run means `x_r` and
//! within-run standard errors `s_r`:
//!
//! ```text
//! mean       = (1/n) Σ x_r
//! sem        = sqrt( Σ (x_r − mean)² / (n − 1) ) / sqrt(n)     (n ≥ 2; across runs)
//! sem_within = (1/n) Σ s_r                                      (the mean within-run error)
//! ```
//!
//! `sem` is the error of the ensemble mean: the runs are independent, so it needs no model of
//! the correlations inside a run. `sem_within/√n` is what it should come out as if the
//! within-run errors were right; a `sem` much larger says they are not. Runs are taken in
//! member order, so the sums do not depend on where the runs came from.
//!
//! Counts are pooled: the Coulomb fractions are `Σ sliding / Σ contacts` over all runs (of
//! contact-steps, and of contacts counted once each), and an
//! arc's mean velocity is `Σ_r contacts_r · mean_r / Σ_r contacts_r`. The theory is evaluated
//! at the ensemble's mean upstream area fraction (it is linear in ν) with the grain–obstacle
//! restitution of the contact law, for point grains (the paper's eq. `lift_AD`), and
//! `lift_ratio = mean lift / theory lift`; its error combines the errors of the two
//! (`lift_ratio_sem`, treating them as independent). Where the theory's lift vanishes by
//! symmetry (below 10⁻⁹ of its drag: φ = 0 or −π/2, or a circle) there is no lift ratio. The
//! theory comes from `granlift_theory::theory_beside`, as summary.json's does: for an obstacle
//! it was not derived for (any shape but the ellipse) there is none, and no ratio.
//!
//! [`average_tables`] averages per-run tables (fields, profiles) row by row.

use crate::SweepError;
use granlift_engine::Estimate;
use granlift_engine::Summary;
use granlift_theory::{theory_beside, RunStream};
use serde::Serialize;

/// A quantity over the runs of a point. `None` where there is no data (no run measured it,
/// or fewer than two runs for `sem`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Quantity {
    /// Mean of the run means.
    pub mean: Option<f64>,
    /// Standard error of that mean, from the spread across runs.
    pub sem: Option<f64>,
    /// Mean of the runs' own (within-run) standard errors.
    pub sem_within: Option<f64>,
}

impl Quantity {
    /// From one value per run and, where known, each run's own error.
    pub fn of(values: &[f64], within: &[Option<f64>]) -> Self {
        let n = values.len();
        if n == 0 {
            return Self::default();
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sem = (n >= 2).then(|| {
            let ss: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
            (ss / (n - 1) as f64).sqrt() / (n as f64).sqrt()
        });
        let sem_within = (within.len() == n && within.iter().all(Option::is_some))
            .then(|| within.iter().flatten().sum::<f64>() / n as f64);
        Self {
            mean: Some(mean),
            sem,
            sem_within,
        }
    }

    fn of_estimates<'a>(e: impl Iterator<Item = &'a Estimate>) -> Self {
        // A run without a complete block has no mean of its own.
        let (values, within): (Vec<f64>, Vec<Option<f64>>) =
            e.filter_map(|e| e.mean.map(|m| (m, e.sem))).unzip();
        Self::of(&values, &within)
    }
}

/// The statistics of one grid point: one row of `points.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct PointStats {
    /// Runs that went into the point.
    pub n_runs: usize,
    /// How many of them went past a hard sanity limit (`"valid": false`; their numbers are
    /// in the statistics all the same).
    pub n_invalid: usize,
    /// Lift (force on the obstacle along +y).
    pub lift: Quantity,
    /// Drag (along +x).
    pub drag: Quantity,
    /// Normal-force part of the lift.
    pub lift_normal: Quantity,
    /// Friction part of the lift.
    pub lift_tangential: Quantity,
    /// Normal-force part of the drag.
    pub drag_normal: Quantity,
    /// Friction part of the drag.
    pub drag_tangential: Quantity,
    /// Upstream area fraction ν of the incoming stream.
    pub nu: Quantity,
    /// Dilute-stream lift at the mean ν (point grains).
    pub theory_lift: Option<f64>,
    /// Dilute-stream drag at the mean ν (point grains).
    pub theory_drag: Option<f64>,
    /// Dilute-stream drag at the mean ν for the obstacle enlarged by d/2 (the curve grain
    /// centres hit; the ideal stream matches this one).
    pub theory_drag_enlarged: Option<f64>,
    /// Mean lift over theory lift (`None` where the theory's lift vanishes).
    pub lift_ratio: Option<f64>,
    /// Its standard error.
    pub lift_ratio_sem: Option<f64>,
    /// Mean drag over theory drag (point grains).
    pub drag_ratio: Option<f64>,
    /// Its standard error.
    pub drag_ratio_sem: Option<f64>,
    /// Fraction of grain–obstacle contact-steps at the Coulomb limit, pooled over runs.
    pub coulomb_fraction: Option<f64>,
    /// Standard error of the Coulomb fraction, from the spread of the runs' own fractions.
    pub coulomb_fraction_sem: Option<f64>,
    /// Fraction of grain–obstacle contacts (events) that reached the Coulomb limit, pooled.
    pub coulomb_fraction_contacts: Option<f64>,
    /// Its standard error, from the spread of the runs' own fractions.
    pub coulomb_fraction_contacts_sem: Option<f64>,
    /// Arc AD's contribution to the lift.
    pub lift_ad: Quantity,
    /// Arc AC's contribution to the lift.
    pub lift_ac: Quantity,
    /// Contact-steps on AD over those on AC, pooled.
    pub ad_ac_contacts: Option<f64>,
    /// Mean vx of the grains touching AD over that on AC, pooled.
    pub ad_ac_mean_vx: Option<f64>,
    /// Mean vy of the grains touching AD over that on AC, pooled.
    pub ad_ac_mean_vy: Option<f64>,
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b != 0.0 && a.is_finite() && b.is_finite()).then(|| a / b)
}

/// `r = x/t` and its error from independent errors of `x` and `t`.
fn ratio_with_error(
    x: Quantity,
    t: Option<f64>,
    t_rel_err: Option<f64>,
) -> (Option<f64>, Option<f64>) {
    let (Some(x_mean), Some(t)) = (x.mean, t) else {
        return (None, None);
    };
    let r = ratio(x_mean, t);
    let err = match (r, x.sem, t_rel_err) {
        (Some(r), Some(sx), Some(rt)) => Some(((sx / t).powi(2) + (r * rt).powi(2)).sqrt()),
        _ => None,
    };
    (r, err)
}

/// Pooled contacts and mean velocities of one arc: `(contacts, mean_vx, mean_vy)`.
fn pooled_arc<'a>(
    arcs: impl Iterator<Item = &'a granlift_engine::ArcReport>,
) -> (f64, Option<f64>, Option<f64>) {
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for a in arcs {
        if let (Some(vx), Some(vy)) = (a.mean_vx, a.mean_vy) {
            let c = a.contacts as f64;
            n += c;
            sx += c * vx;
            sy += c * vy;
        }
    }
    (n, ratio(sx, n), ratio(sy, n))
}

impl PointStats {
    /// The statistics of the runs of one grid point, given in member order. Their
    /// configurations must agree in everything but `system.seed` (a summary's configuration
    /// is the engine's, without the output switches that may differ between members); `name`
    /// is the point's name (for messages).
    pub fn from_runs(name: &str, runs: &[&Summary]) -> Result<Self, SweepError> {
        let Some(first) = runs.first() else {
            return Ok(Self::default());
        };
        // The members of an ensemble differ in their seed.
        let physics = |c: &granlift_engine::Config| {
            let mut c = c.clone();
            c.system.seed = 0;
            c
        };
        let reference = physics(&first.config);
        if runs[1..].iter().any(|r| physics(&r.config) != reference) {
            return Err(SweepError::Ensemble(format!(
                "the runs of point {name} differ in more than the seed"
            )));
        }
        let q = |f: fn(&Summary) -> &Estimate| Quantity::of_estimates(runs.iter().map(|s| f(s)));
        let nu_values: Vec<f64> = runs
            .iter()
            .filter_map(|s| s.upstream_area_fraction)
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
        let nu = Quantity::of(&nu_values, &[]);
        let cfg = &first.config;
        // The one theory-beside-a-run function: none (and so no ratio) for a shape it was not
        // derived for, or a law without a closed-form restitution.
        let stream = RunStream {
            nu: nu.mean,
            u: cfg.flow.u,
            m: granlift_engine::MASS,
            d: 2.0 * granlift_engine::RADIUS,
            e: first.restitution.grain_obstacle.exact,
        };
        let shape = cfg.obstacle_shape().map_err(|e| {
            SweepError::Ensemble(format!(
                "point {name}: the runs' obstacle cannot be built: {e}"
            ))
        })?;
        let theory = theory_beside(shape.as_ref(), &stream)
            .map_err(|source| SweepError::Theory {
                point: name.to_string(),
                source,
            })?
            .theory;
        // The theory is ν times a constant: its relative error is ν's.
        let nu_rel = nu.mean.zip(nu.sem).map(|(m, s)| s / m);
        let lift = q(|s| &s.lift);
        let drag = q(|s| &s.drag);
        // Where the theory's lift vanishes by symmetry (φ = 0, −π/2, a circle) it is a
        // rounding residue, and no ratio is formed with it.
        let theory_lift = theory.and_then(|t| t.lift_for_ratio());
        let (lift_ratio, lift_ratio_sem) = ratio_with_error(lift, theory_lift, nu_rel);
        let (drag_ratio, drag_ratio_sem) = ratio_with_error(drag, theory.map(|t| t.drag), nu_rel);
        let (sliding, contacts) = runs.iter().fold((0u64, 0u64), |(s, c), r| {
            (
                s + r.diagnostics.sliding_contacts,
                c + r.diagnostics.obstacle_contacts,
            )
        });
        let (ad_n, ad_vx, ad_vy) = pooled_arc(runs.iter().map(|s| &s.arcs.AD));
        let (ac_n, ac_vx, ac_vy) = pooled_arc(runs.iter().map(|s| &s.arcs.AC));
        let per_run_opt = |f: fn(&Summary) -> Option<f64>| {
            let v: Vec<f64> = runs.iter().filter_map(|s| f(s)).collect();
            Quantity::of(&v, &[])
        };
        let per_run = |f: fn(&Summary) -> f64| {
            let v: Vec<f64> = runs
                .iter()
                .filter(|s| s.measured_steps > 0)
                .map(|s| f(s))
                .collect();
            Quantity::of(&v, &[])
        };
        Ok(Self {
            n_runs: runs.len(),
            n_invalid: runs.iter().filter(|r| !r.valid).count(),
            lift,
            drag,
            lift_normal: q(|s| &s.lift_normal),
            lift_tangential: q(|s| &s.lift_tangential),
            drag_normal: q(|s| &s.drag_normal),
            drag_tangential: q(|s| &s.drag_tangential),
            nu,
            theory_lift: theory.map(|t| t.lift),
            theory_drag: theory.map(|t| t.drag),
            theory_drag_enlarged: theory.map(|t| t.drag_enlarged),
            lift_ratio,
            lift_ratio_sem,
            drag_ratio,
            drag_ratio_sem,
            coulomb_fraction: ratio(sliding as f64, contacts as f64),
            coulomb_fraction_sem: per_run_opt(|s| s.coulomb_fraction).sem,
            coulomb_fraction_contacts_sem: per_run_opt(|s| s.coulomb_fraction_contacts).sem,
            coulomb_fraction_contacts: {
                let (s, c) = runs.iter().fold((0u64, 0u64), |(s, c), r| {
                    (s + r.sliding_contact_events, c + r.obstacle_contact_events)
                });
                ratio(s as f64, c as f64)
            },
            lift_ad: per_run(|s| s.arcs.AD.lift),
            lift_ac: per_run(|s| s.arcs.AC.lift),
            ad_ac_contacts: ratio(ad_n, ac_n),
            ad_ac_mean_vx: ad_vx.zip(ac_vx).and_then(|(a, b)| ratio(a, b)),
            ad_ac_mean_vy: ad_vy.zip(ac_vy).and_then(|(a, b)| ratio(a, b)),
        })
    }
}

/// How a column of per-run tables is combined across runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Combine {
    /// An identifying column (bin index, bin centre): must be equal in every run.
    Key,
    /// Summed (counts).
    Sum,
    /// Averaged over the runs that have a value.
    Mean,
    /// Averaged with the weights of another column (a mean velocity, weighted by the number of
    /// grains or contacts it was taken over); empty where the weights sum to zero.
    WeightedBy(String),
}

/// A table of numbers; `None` is an empty cell (no data).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<Option<f64>>>,
}

/// Combines per-run tables of the same shape row by row, column by column as `rule` says.
/// Runs are taken in the order given.
pub fn average_tables(
    tables: &[Table],
    rule: impl Fn(&str) -> Combine,
) -> Result<Table, SweepError> {
    let Some(first) = tables.first() else {
        return Ok(Table::default());
    };
    let bad = |m: String| Err(SweepError::Ensemble(m));
    for t in tables {
        if t.header != first.header || t.rows.len() != first.rows.len() {
            return bad("the runs' tables differ in their columns or rows".into());
        }
        if t.rows.iter().any(|r| r.len() != t.header.len()) {
            return bad("a table row has the wrong number of cells".into());
        }
    }
    let rules: Vec<Combine> = first.header.iter().map(|h| rule(h)).collect();
    let col = |name: &str| first.header.iter().position(|h| h == name);
    let mut weight_of = Vec::with_capacity(rules.len());
    for r in &rules {
        weight_of.push(match r {
            Combine::WeightedBy(w) => match col(w) {
                Some(c) => Some(c),
                None => return bad(format!("no weight column `{w}`")),
            },
            _ => None,
        });
    }
    let mut rows = Vec::with_capacity(first.rows.len());
    for i in 0..first.rows.len() {
        let mut row = Vec::with_capacity(rules.len());
        for (c, r) in rules.iter().enumerate() {
            let cells = tables.iter().map(|t| t.rows[i][c]);
            let v = match r {
                Combine::Key => {
                    if tables.iter().any(|t| t.rows[i][c] != first.rows[i][c]) {
                        return bad(format!(
                            "row {i}: column `{}` differs between runs",
                            first.header[c]
                        ));
                    }
                    first.rows[i][c]
                }
                Combine::Sum => {
                    let v: Vec<f64> = cells.flatten().collect();
                    (!v.is_empty()).then(|| v.iter().sum())
                }
                Combine::Mean => {
                    let v: Vec<f64> = cells.flatten().collect();
                    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
                }
                Combine::WeightedBy(_) => {
                    let w = weight_of[c].unwrap_or(c);
                    let (mut sw, mut swx) = (0.0, 0.0);
                    for t in tables {
                        if let (Some(x), Some(wt)) = (t.rows[i][c], t.rows[i][w]) {
                            sw += wt;
                            swx += wt * x;
                        }
                    }
                    ratio(swx, sw)
                }
            };
            row.push(v);
        }
        rows.push(row);
    }
    Ok(Table {
        header: first.header.clone(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantity_of_one_run_is_that_run_and_has_no_spread() {
        let q = Quantity::of(&[2.5], &[Some(0.1)]);
        assert_eq!((q.mean, q.sem, q.sem_within), (Some(2.5), None, Some(0.1)));
        let q = Quantity::of(&[1.0, 2.0, 4.0], &[Some(0.1), None, Some(0.3)]);
        assert_eq!(q.mean, Some(7.0 / 3.0));
        assert_eq!(q.sem_within, None);
        assert_eq!(Quantity::of(&[], &[]), Quantity::default());
    }

    #[test]
    fn tables_combine_by_their_rules() {
        let t = |n: f64, v: Option<f64>| Table {
            header: vec!["bin".into(), "n".into(), "v".into(), "d".into()],
            rows: vec![vec![Some(0.0), Some(n), v, Some(n / 10.0)]],
        };
        let rule = |h: &str| match h {
            "bin" => Combine::Key,
            "n" => Combine::Sum,
            "v" => Combine::WeightedBy("n".into()),
            _ => Combine::Mean,
        };
        let m =
            average_tables(&[t(1.0, Some(2.0)), t(3.0, Some(6.0)), t(0.0, None)], rule).unwrap();
        assert_eq!(
            m.rows[0],
            [Some(0.0), Some(4.0), Some(5.0), Some(4.0 / 30.0)]
        );
        // No weight anywhere: no mean.
        let m = average_tables(&[t(0.0, None)], rule).unwrap();
        assert_eq!(m.rows[0][2], None);
        let mut other = t(1.0, None);
        other.rows[0][0] = Some(1.0);
        assert!(average_tables(&[t(1.0, None), other], rule).is_err());
    }
}
