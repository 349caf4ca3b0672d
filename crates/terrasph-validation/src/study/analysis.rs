//! What the runs show: distance to the converged solution, the Pareto front, convergence
//! orders and each knob's effect.

use serde::Serialize;

use super::{Grid, Point, Setting};
use crate::{sig, sig_trim};

/// The self-convergence order of one knob setting.
#[derive(Clone, Debug, Serialize)]
pub struct Order {
    /// The knobs (resolution aside).
    pub knobs: String,
    /// The three resolutions used.
    pub resolutions: [u32; 3],
    /// ln(|o₁ − o₂| / |o₂ − o₃|) / ln r \[-\].
    pub order: f64,
}

/// Relative distance of `o` to `r`, component-wise mean of |o − r| / |r| \[-\].
pub fn rel_distance(o: &[f64], r: &[f64]) -> f64 {
    if o.len() != r.len() || o.is_empty() {
        return f64::NAN;
    }
    o.iter().zip(r).map(|(a, b)| (a - b).abs() / b.abs().max(1e-300)).sum::<f64>() / o.len() as f64
}

/// Indices of the points on the Pareto front of (cost, error): no other point is at most as
/// costly and at most as wrong and better in one of them. Non-finite points are never on it.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    (0..points.len())
        .filter(|&i| {
            ok(&points[i])
                && !points.iter().enumerate().any(|(j, q)| {
                    j != i
                        && ok(q)
                        && q.0 <= points[i].0
                        && q.1 <= points[i].1
                        && (q.0 < points[i].0 || q.1 < points[i].1)
                })
        })
        .collect()
}

/// Self-convergence order from observables at three resolutions each a factor `ratio` finer:
/// log(|o₁ − o₂| / |o₂ − o₃|) / log(ratio), with |a − b| = Σ_c |a_c − b_c| / |o₃,c| (every
/// difference scaled by the finest run).
pub fn self_convergence_order(o1: &[f64], o2: &[f64], o3: &[f64], ratio: f64) -> f64 {
    let d = |a: &[f64], b: &[f64]| -> f64 {
        a.iter().zip(b).zip(o3).map(|((x, y), s)| (x - y).abs() / s.abs().max(1e-300)).sum()
    };
    if o1.len() != o3.len() || o2.len() != o3.len() || o3.is_empty() {
        return f64::NAN;
    }
    (d(o1, o2) / d(o2, o3)).ln() / ratio.ln()
}

/// Self-convergence orders of each knob setting over every triple of successive resolutions
/// in a constant ratio r (within 3 %): p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r.
pub(super) fn orders(grid: &Grid, points: &[Point]) -> Vec<Order> {
    let mut out = Vec::new();
    let knob_sets: Vec<String> = {
        let mut k: Vec<String> = points.iter().map(|p| p.setting.knobs()).collect();
        k.dedup();
        let mut seen = Vec::new();
        for x in k {
            if !seen.contains(&x) {
                seen.push(x);
            }
        }
        seen
    };
    for knobs in knob_sets {
        let at = |r: u32| points.iter().find(|p| p.setting.resolution == r && p.setting.knobs() == knobs);
        for w in grid.resolutions.windows(3) {
            let (r1, r2) = (w[1] as f64 / w[0] as f64, w[2] as f64 / w[1] as f64);
            if (r2 / r1 - 1.0).abs() > 0.03 {
                continue;
            }
            if let (Some(a), Some(b), Some(c)) = (at(w[0]), at(w[1]), at(w[2]))
                && a.failed.is_none()
                && b.failed.is_none()
                && c.failed.is_none()
            {
                out.push(Order {
                    knobs: knobs.clone(),
                    resolutions: [w[0], w[1], w[2]],
                    order: self_convergence_order(
                        &a.observable,
                        &b.observable,
                        &c.observable,
                        (r1 * r2).sqrt(),
                    ),
                });
            }
        }
    }
    out
}

/// Geometric mean of the ratios.
fn geo_mean(r: &[f64]) -> f64 {
    let ok: Vec<f64> = r.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
    if ok.is_empty() {
        return f64::NAN;
    }
    (ok.iter().map(|x| x.ln()).sum::<f64>() / ok.len() as f64).exp()
}

/// Whether `q` is `p` with only the knob `name` changed.
fn twins(name: &str, p: &Point, q: &Point) -> bool {
    let mut s = q.setting.clone();
    match name {
        "kernel" => s.kernel = p.setting.kernel.clone(),
        "integrator" => s.integrator = p.setting.integrator.clone(),
        "δ" => s.delta = p.setting.delta,
        "skin" => s.skin = p.setting.skin,
        _ => s.cfl = p.setting.cfl,
    }
    s == p.setting
}

/// One sentence per knob with several values: the geometric-mean ratio of error and of wall
/// time between matched settings (all other knobs equal), below the finest resolution (whose
/// error is only the spread about the reference).
pub(super) fn effects(grid: &Grid, points: &[Point]) -> Vec<String> {
    let finest = *grid.resolutions.last().unwrap_or(&0);
    let mut out = Vec::new();
    type Pick = fn(&Setting) -> String;
    let knobs: [(&str, Pick); 5] = [
        ("kernel", |s| s.kernel.clone()),
        ("integrator", |s| s.integrator.clone()),
        ("δ", |s| sig_trim(s.delta, 6)),
        ("CFL", |s| sig_trim(s.cfl, 6)),
        ("skin", |s| sig_trim(s.skin, 6)),
    ];
    for (name, pick) in knobs {
        let mut values: Vec<String> = points.iter().map(|p| pick(&p.setting)).collect();
        values.sort();
        values.dedup();
        if values.len() < 2 {
            continue;
        }
        let base = &values[0];
        for other in &values[1..] {
            let (mut err, mut cost, mut exp) = (Vec::new(), Vec::new(), Vec::new());
            // the largest relative difference of the observables between twins (all
            // resolutions), and the fraction of evaluations that rebuilt the neighbour grid
            let (mut diff, mut rebuilt) = (0.0f64, Vec::new());
            for p in points.iter().filter(|p| pick(&p.setting) == *base) {
                if let Some(q) = points.iter().find(|q| pick(&q.setting) == *other && twins(name, p, q)) {
                    if p.observable.len() == q.observable.len() {
                        for (a, b) in p.observable.iter().zip(&q.observable) {
                            diff = diff.max((a - b).abs() / a.abs().max(1e-300));
                        }
                    }
                    rebuilt.push(q.rebuild_fraction);
                }
            }
            for p in points.iter().filter(|p| pick(&p.setting) == *base && p.setting.resolution < finest) {
                let twin = points.iter().find(|q| pick(&q.setting) == *other && twins(name, p, q));
                if let Some(q) = twin {
                    err.push(q.error / p.error);
                    cost.push(q.wall_time / p.wall_time);
                    exp.push(q.experiment / p.experiment);
                }
            }
            if err.is_empty() {
                continue;
            }
            let extra = if name == "skin" {
                format!(
                    " The observable differs from the run with skin {base} by at most {} (relative, \
                     over every component and resolution); the grid was rebuilt at {} % of the \
                     evaluations on average.",
                    sig(diff, 2),
                    sig(100.0 * rebuilt.iter().sum::<f64>() / rebuilt.len().max(1) as f64, 3)
                )
            } else if name == "CFL" {
                format!(
                    " The observable differs from the run at CFL {base} by at most {} (relative, \
                     every component and resolution).",
                    sig(diff, 2)
                )
            } else {
                String::new()
            };
            out.push(format!(
                "**{name}** {other} instead of {base}: error against the converged solution ×{}, \
                 wall time ×{}, distance to the experiment ×{} (geometric means over {} matched \
                 pairs below the finest resolution).{extra}",
                sig(geo_mean(&err), 3),
                sig(geo_mean(&cost), 3),
                sig(geo_mean(&exp), 3),
                err.len()
            ));
        }
    }
    // Resolution: each doubling.
    let mut err = Vec::new();
    let mut cost = Vec::new();
    for w in grid.resolutions.windows(2) {
        if w[1] == finest {
            continue;
        }
        for p in points.iter().filter(|p| p.setting.resolution == w[0]) {
            let mut s = p.setting.clone();
            s.resolution = w[1];
            if let Some(q) = points.iter().find(|q| q.setting == s) {
                err.push(q.error / p.error);
                cost.push(q.wall_time / p.wall_time);
            }
        }
    }
    if !err.is_empty() {
        let steps = grid.resolutions.len().saturating_sub(1).max(1) as f64;
        let ratio = (*grid.resolutions.last().unwrap_or(&1) as f64
            / *grid.resolutions.first().unwrap_or(&1) as f64)
            .powf(1.0 / steps);
        out.push(format!(
            "**resolution** refined one step of the grid (×{} particles per length): error ×{}, \
             wall time ×{} (geometric means over {} pairs, the finest resolution excluded).",
            sig(ratio, 3),
            sig(geo_mean(&err), 3),
            sig(geo_mean(&cost), 3),
            err.len()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_the_undominated() {
        // (cost, error)
        let pts = [(1.0, 0.5), (2.0, 0.2), (3.0, 0.3), (4.0, 0.05), (1.0, 0.6), (f64::NAN, 0.0)];
        assert_eq!(pareto_front(&pts), vec![0, 1, 3]);
    }

    #[test]
    fn self_convergence_order_of_a_second_order_sequence() {
        // o(h) = 1 + h² with h = 1, 1/2, 1/4
        let o = |h: f64| vec![1.0 + h * h, 2.0 + 2.0 * h * h];
        let p = self_convergence_order(&o(1.0), &o(0.5), &o(0.25), 2.0);
        assert!((p - 2.0).abs() < 0.05, "{p}");
    }

    #[test]
    fn distances_and_means() {
        assert!((rel_distance(&[1.1, 1.8], &[1.0, 2.0]) - 0.1).abs() < 1e-12, "mean of 0.1 and 0.1");
        assert!(rel_distance(&[1.0], &[1.0, 2.0]).is_nan(), "lengths differ");
        assert!(rel_distance(&[], &[]).is_nan());
        assert!((geo_mean(&[2.0, 8.0, f64::NAN, -1.0]) - 4.0).abs() < 1e-12, "non-positive ratios left out");
        assert!(geo_mean(&[]).is_nan());
    }
}
