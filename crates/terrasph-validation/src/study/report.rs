//! The study's report: the markdown table and text, and the error-against-cost plots.

use super::{Point, Study};
use crate::svg::{LegendAt, Marker, PALETTE, Plot};
use crate::{sig, sig_trim};

impl Study {
    /// Number of plotted series: distinct knob settings (resolution aside), one legend row each.
    fn series_count(&self) -> usize {
        self.points.iter().map(|p| p.setting.knobs()).collect::<std::collections::BTreeSet<_>>().len()
    }

    /// The report in markdown.
    pub fn to_markdown(&self) -> String {
        let case = self.case;
        let mut s = String::new();
        s.push_str(&format!("# Study: {} — error against wall time\n\n", case.name()));
        s.push_str(&format!("Made by:\n\n```\n{}\n```\n\n", self.command));
        s.push_str(&format!(
            "{} runs on {} thread(s), {} of wall time in all. Scenario `assets/scenarios/{}`, \
             dx = {} m / resolution, run to t = {} s. Observable: {}.\n\n",
            self.points.len(),
            self.threads,
            crate::report::duration(self.wall_time),
            case.scenario(),
            sig_trim(case.length(), 6),
            sig(case.end_time(), 4),
            case.observables().join(", ")
        ));
        s.push_str(&format!(
            "**Error** = mean relative distance of the observable to the converged solution, the \
             mean over the {} runs at the finest resolution ({} = {}): {}. At that resolution the \
             error is only the spread of the settings about their mean. **Experiment** = mean \
             relative distance to {}. Wall times are of a shared, loaded 2-core machine: compare \
             them within this table only.\n\n",
            self.points
                .iter()
                .filter(|p| Some(&p.setting.resolution) == self.grid.resolutions.last())
                .count(),
            case.resolution_name(),
            self.grid.resolutions.last().copied().unwrap_or(0),
            self.reference.iter().map(|r| sig(*r, 5)).collect::<Vec<_>>().join(", "),
            case.reference_name()
        ));
        s.push_str("![error against wall time](study.png)\n\n(also as [study.svg](study.svg))\n\n");
        if !self.effects.is_empty() {
            s.push_str("## Each knob's effect\n\n");
            for e in &self.effects {
                s.push_str(&format!("- {e}\n"));
            }
            s.push('\n');
        }
        if !self.orders.is_empty() {
            s.push_str("## Convergence order with resolution\n\n");
            s.push_str("Self-convergence p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r from three resolutions in a constant ratio r (differences scaled by the finest of the three).\n\n");
            s.push_str("| knobs | resolutions | p |\n|---|---|---|\n");
            for o in &self.orders {
                s.push_str(&format!(
                    "| {} | {}, {}, {} | {} |\n",
                    o.knobs,
                    o.resolutions[0],
                    o.resolutions[1],
                    o.resolutions[2],
                    sig(o.order, 3)
                ));
            }
            s.push('\n');
        }
        s.push_str("## Every run\n\n");
        s.push_str(&format!(
            "| {} | kernel | integrator | δ | CFL | skin | particles | steps | wall time [s] | particle-steps/s | {} | error [%] | experiment [%] | Pareto |\n",
            case.resolution_name(),
            case.observables().join(" | ")
        ));
        s.push_str(&format!("|{}\n", "---|".repeat(13 + case.observables().len())));
        for p in &self.points {
            let obs = if p.observable.is_empty() {
                vec!["failed".to_string(); case.observables().len()]
            } else {
                p.observable.iter().map(|o| sig(*o, 4)).collect()
            };
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                p.setting.resolution,
                p.setting.kernel,
                p.setting.integrator,
                sig_trim(p.setting.delta, 4),
                sig_trim(p.setting.cfl, 4),
                sig_trim(p.setting.skin, 4),
                p.particles,
                p.steps,
                sig(p.wall_time, 3),
                sig(p.particle_steps_per_second, 3),
                obs.join(" | "),
                sig(100.0 * p.error, 3),
                sig(100.0 * p.experiment, 3),
                if p.pareto { "●" } else { "" }
            ));
        }
        for p in self.points.iter().filter(|p| p.failed.is_some()) {
            s.push_str(&format!(
                "\n**Failed**: {} = {}, {}: {}\n",
                case.resolution_name(),
                p.setting.resolution,
                p.setting.knobs(),
                p.failed.as_deref().unwrap_or("")
            ));
        }
        s.push_str("\nEach run again: `terrasph run` with the `--set` overrides listed in `study.json` (`points[].command`).\n");
        s
    }

    /// Error against wall time on log₁₀ axes for the renderer (PNG): one marker per setting
    /// (colour: kernel and δ; circle: leap-frog, triangle: symplectic), the Pareto front a
    /// dashed line through ringed points.
    pub fn plot_png(&self) -> terrasph_render::XyPlot {
        use terrasph_render::{LegendCorner, MarkerShape, XyPlot};
        let mut plot = XyPlot::new(
            &format!("Study {}: error against cost", self.case.name()),
            "wall time [s]",
            "error against the converged solution [-]",
        );
        plot.x.log = true;
        plot.y.log = true;
        plot.legend = LegendCorner::TopRight;
        let ok =
            |p: &Point| p.wall_time > 0.0 && p.error > 0.0 && p.wall_time.is_finite() && p.error.is_finite();
        let (ys, xs): (Vec<f64>, Vec<f64>) =
            self.points.iter().filter(|p| ok(p)).map(|p| (p.error.log10(), p.wall_time.log10())).unzip();
        if let (Some(lo), Some(hi)) =
            (ys.iter().copied().reduce(f64::min), ys.iter().copied().reduce(f64::max))
        {
            let series = self.series_count();
            // headroom above the data for the legend
            plot.y.range = Some((10f64.powf(lo.floor()), 10f64.powf(hi.ceil() + 0.18 * (series + 2) as f64)));
        }
        if let (Some(lo), Some(hi)) =
            (xs.iter().copied().reduce(f64::min), xs.iter().copied().reduce(f64::max))
        {
            plot.x.range = Some((10f64.powf(lo.floor()), 10f64.powf(hi.ceil())));
        }
        let mut front: Vec<(f64, f64)> =
            self.points.iter().filter(|p| p.pareto && ok(p)).map(|p| (p.wall_time, p.error)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot.line("Pareto front", front.clone(), [120, 120, 120], true);
        let colour_keys: Vec<String> = {
            let mut c = Vec::new();
            for p in &self.points {
                let k = format!("{}, δ = {}", p.setting.kernel, sig_trim(p.setting.delta, 4));
                if !c.contains(&k) {
                    c.push(k);
                }
            }
            c
        };
        let mut knobs: Vec<String> = Vec::new();
        for p in &self.points {
            if !knobs.contains(&p.setting.knobs()) {
                knobs.push(p.setting.knobs());
            }
        }
        for k in &knobs {
            let pts: Vec<&Point> = self.points.iter().filter(|p| p.setting.knobs() == *k).collect();
            let Some(first) = pts.first() else { continue };
            let ck = format!("{}, δ = {}", first.setting.kernel, sig_trim(first.setting.delta, 4));
            // colour by kernel and δ; by series when those do not vary (e.g. a skin study)
            let key = if colour_keys.len() > 1 {
                colour_keys.iter().position(|c| *c == ck).unwrap_or(0)
            } else {
                knobs.iter().position(|x| x == k).unwrap_or(0)
            };
            let colour = crate::svg::rgb(PALETTE[key % PALETTE.len()]);
            let shape = if first.setting.integrator == "Symplectic" {
                MarkerShape::Triangle
            } else {
                MarkerShape::Circle
            };
            plot.markers(
                k,
                pts.iter().filter(|p| ok(p)).map(|p| (p.wall_time, p.error)).collect(),
                colour,
                shape,
                7.0,
            );
        }
        plot.markers("", front, [0, 0, 0], MarkerShape::Ring, 12.0);
        plot
    }

    /// log₁₀ error against log₁₀ wall time, one marker per setting, the Pareto front dashed.
    pub fn plot(&self) -> Plot {
        let mut plot = Plot::new(
            &format!("Study {}: error against cost", self.case.name()),
            "log₁₀ wall time [s]",
            "log₁₀ error against the converged solution [-]",
        );
        plot.legend = LegendAt::TopRight;
        // headroom above the data for the legend (one decade per four series)
        let ys: Vec<f64> = self.points.iter().map(|p| p.error.log10()).filter(|y| y.is_finite()).collect();
        if let (Some(lo), Some(hi)) =
            (ys.iter().copied().reduce(f64::min), ys.iter().copied().reduce(f64::max))
        {
            let series = self.series_count();
            plot.y_range =
                Some(((2.0 * lo).floor() / 2.0, (2.0 * hi).ceil() / 2.0 + 0.25 * (series + 1) as f64));
        }
        let mut knobs: Vec<String> = Vec::new();
        for p in &self.points {
            if !knobs.contains(&p.setting.knobs()) {
                knobs.push(p.setting.knobs());
            }
        }
        let marker_of =
            |integrator: &str| if integrator == "Symplectic" { Marker::Triangle } else { Marker::Circle };
        let log = |p: &Point| (p.wall_time.log10(), p.error.log10());
        let mut front: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.pareto)
            .map(log)
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot.line("Pareto front", front, "#888888", true);
        let colour_keys: Vec<String> = {
            let mut c = Vec::new();
            for p in &self.points {
                let k = format!("{}, δ = {}", p.setting.kernel, sig_trim(p.setting.delta, 4));
                if !c.contains(&k) {
                    c.push(k);
                }
            }
            c
        };
        for k in &knobs {
            let pts: Vec<&Point> = self.points.iter().filter(|p| p.setting.knobs() == *k).collect();
            let Some(first) = pts.first() else { continue };
            let ck = format!("{}, δ = {}", first.setting.kernel, sig_trim(first.setting.delta, 4));
            let colour = PALETTE[colour_keys.iter().position(|c| *c == ck).unwrap_or(0) % PALETTE.len()];
            let data: Vec<(f64, f64)> =
                pts.iter().map(|p| log(p)).filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
            plot.markers(k, data, colour, marker_of(&first.setting.integrator), 5.0);
        }
        plot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{Grid, StudyCase};

    fn study() -> Study {
        let grid = Grid { resolutions: vec![10, 20], ..Grid::default() };
        let point =
            |setting: crate::study::Setting, wall_time: f64, error: f64, failed: Option<&str>| Point {
                command: "terrasph run".into(),
                setting,
                particles: 100,
                steps: 10,
                wall_time,
                particle_steps_per_second: 1000.0 / wall_time,
                rebuild_fraction: 1.0,
                observable: if failed.is_some() { Vec::new() } else { vec![0.5, 0.9] },
                error,
                experiment: 0.1,
                pareto: failed.is_none(),
                failed: failed.map(String::from),
            };
        let settings = grid.settings();
        Study {
            case: StudyCase::ColumnCollapse,
            command: "terrasph study column-collapse".into(),
            points: vec![
                point(settings[0].clone(), 1.0, 0.2, None),
                point(settings[1].clone(), 4.0, f64::NAN, Some("unstable")),
            ],
            grid,
            reference: vec![0.5, 0.9],
            orders: Vec::new(),
            effects: vec!["**kernel** ...".into()],
            threads: 2,
            wall_time: 5.0,
        }
    }

    #[test]
    fn markdown_lists_every_run_and_the_failures() {
        let md = study().to_markdown();
        assert!(md.starts_with("# Study: column-collapse — error against wall time\n"), "{md}");
        assert!(md.contains("## Each knob's effect\n\n- **kernel** ...\n"), "{md}");
        assert!(!md.contains("## Convergence order"), "no orders, no section");
        assert!(md.contains("| 10 | CubicSpline | LeapFrog |"), "{md}");
        assert!(md.contains("| failed | failed |"), "{md}");
        assert!(
            md.contains("**Failed**: H₀/dx = 20, CubicSpline, LeapFrog, δ = 0, CFL 0.25: unstable"),
            "{md}"
        );
    }

    #[test]
    fn plots_leave_out_what_log_axes_cannot_show() {
        let s = study();
        assert_eq!(s.series_count(), 1);
        let svg = s.plot().to_svg();
        assert!(svg.contains("Study column-collapse"));
        let png = s.plot_png();
        assert!(png.x.log && png.y.log);
    }
}
