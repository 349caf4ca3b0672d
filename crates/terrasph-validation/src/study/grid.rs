//! The grid of knob values a study combines, and one combination of them.

use serde::Serialize;

use super::StudyCase;
use crate::sig_trim;

/// Kernel names accepted by the grid (the scenario's `numerics.kernel` values).
pub const KERNELS: [&str; 2] = ["CubicSpline", "WendlandC2"];
/// Integrator names accepted by the grid (`numerics.integrator`).
pub const INTEGRATORS: [&str; 2] = ["LeapFrog", "Symplectic"];

/// The knob values to combine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// Resolutions (particles per the case's length).
    pub resolutions: Vec<u32>,
    /// Kernels.
    pub kernels: Vec<String>,
    /// Integrators.
    pub integrators: Vec<String>,
    /// Density diffusion δ values.
    pub deltas: Vec<f64>,
    /// CFL factors.
    pub cfls: Vec<f64>,
    /// Verlet skins of the neighbour grid (`numerics.neighbour_skin`; 0 = rebuilt every step).
    pub skins: Vec<f64>,
}

impl Default for Grid {
    /// Resolutions 10, 20, 40; the scenario's other knobs (cubic spline, leap-frog, δ = 0,
    /// CFL 0.25).
    fn default() -> Self {
        Grid {
            resolutions: vec![10, 20, 40],
            kernels: vec![KERNELS[0].into()],
            integrators: vec![INTEGRATORS[0].into()],
            deltas: vec![0.0],
            cfls: vec![0.25],
            skins: vec![0.0],
        }
    }
}
impl Grid {
    /// Parse `KEY=V1,V2,...` entries (`res`, `kernel`, `integrator`, `delta`, `cfl`, `skin`) over the
    /// defaults; each entry replaces that knob's list.
    ///
    /// # Errors
    /// [`GridError`] for the first entry (and, in it, the first value) that is not valid.
    pub fn parse(entries: &[String]) -> Result<Grid, GridError> {
        let mut g = Grid::default();
        for e in entries {
            let entry = || e.clone();
            let Some((key, values)) = e.split_once('=') else {
                return Err(GridError::NoEquals { entry: entry() });
            };
            let vals: Vec<&str> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).collect();
            if vals.is_empty() {
                return Err(GridError::NoValues { entry: entry() });
            }
            let num = |v: &str| -> Result<f64, GridError> {
                v.parse::<f64>().map_err(|source| GridError::NotANumber {
                    entry: entry(),
                    value: v.to_string(),
                    source,
                })
            };
            // numbers, each within the knob's interval `ok`, else out of range
            let in_range =
                |vals: &[&str], ok: fn(f64) -> bool, what: &'static str, interval: &'static str| {
                    vals.iter()
                        .map(|v| {
                            num(v).and_then(|x| {
                                if ok(x) {
                                    Ok(x)
                                } else {
                                    Err(GridError::OutOfRange { entry: entry(), what, value: x, interval })
                                }
                            })
                        })
                        .collect::<Result<Vec<f64>, GridError>>()
                };
            let name = |v: &str, allowed: &'static [&'static str]| -> Result<String, GridError> {
                allowed
                    .iter()
                    .find(|a| a.eq_ignore_ascii_case(v))
                    .map(|a| a.to_string())
                    .ok_or_else(|| GridError::NotOneOf { entry: entry(), value: v.to_string(), allowed })
            };
            match key.trim() {
                "res" | "resolution" => {
                    g.resolutions = vals
                        .iter()
                        .map(|v| match v.parse::<u32>() {
                            Ok(n) if n >= 2 => Ok(n),
                            _ => Err(GridError::NotAResolution { entry: entry(), value: v.to_string() }),
                        })
                        .collect::<Result<_, _>>()?
                }
                "kernel" => g.kernels = vals.iter().map(|v| name(v, &KERNELS)).collect::<Result<_, _>>()?,
                "integrator" => {
                    g.integrators = vals.iter().map(|v| name(v, &INTEGRATORS)).collect::<Result<_, _>>()?
                }
                "delta" | "density_diffusion" => {
                    g.deltas = in_range(&vals, |d| (0.0..=1.0).contains(&d), "δ =", "[0, 1]")?
                }
                "cfl" => g.cfls = in_range(&vals, |c| c > 0.0 && c <= 1.0, "CFL", "(0, 1]")?,
                "skin" | "neighbour_skin" => {
                    g.skins = in_range(&vals, |x| (0.0..=1.0).contains(&x), "skin", "[0, 1]")?
                }
                other => return Err(GridError::UnknownKnob { entry: entry(), knob: other.to_string() }),
            }
        }
        g.resolutions.sort_unstable();
        g.resolutions.dedup();
        Ok(g)
    }

    /// Every combination, resolution varying slowest (coarse runs first).
    pub fn settings(&self) -> Vec<Setting> {
        let mut out = Vec::new();
        for &resolution in &self.resolutions {
            for kernel in &self.kernels {
                for integrator in &self.integrators {
                    for &delta in &self.deltas {
                        for &cfl in &self.cfls {
                            for &skin in &self.skins {
                                out.push(Setting {
                                    resolution,
                                    kernel: kernel.clone(),
                                    integrator: integrator.clone(),
                                    delta,
                                    cfl,
                                    skin,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The `--grid` arguments that give this grid.
    pub fn args(&self) -> String {
        let join = |v: Vec<String>| v.join(",");
        format!(
            "--grid res={} --grid kernel={} --grid integrator={} --grid delta={} --grid cfl={}{}",
            join(self.resolutions.iter().map(|r| r.to_string()).collect()),
            self.kernels.join(","),
            self.integrators.join(","),
            join(self.deltas.iter().map(|d| sig_trim(*d, 6)).collect()),
            join(self.cfls.iter().map(|c| sig_trim(*c, 6)).collect()),
            if self.skins == [0.0] {
                String::new()
            } else {
                format!(" --grid skin={}", join(self.skins.iter().map(|c| sig_trim(*c, 6)).collect()))
            },
        )
    }
}

/// One combination of knob values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setting {
    /// Particles per the case's length.
    pub resolution: u32,
    /// Kernel name.
    pub kernel: String,
    /// Integrator name.
    pub integrator: String,
    /// Density diffusion δ \[-\].
    pub delta: f64,
    /// CFL factor \[-\].
    pub cfl: f64,
    /// Verlet skin of the neighbour grid \[-\] (fraction of 2h; 0 = rebuilt every step).
    pub skin: f64,
}

impl Setting {
    /// The knobs other than the resolution, as a label (`WendlandC2, Symplectic, δ = 0.1,
    /// CFL 0.25`, and `, skin 0.2` with a neighbour skin).
    pub fn knobs(&self) -> String {
        let skin = if self.skin > 0.0 { format!(", skin {}", sig_trim(self.skin, 6)) } else { String::new() };
        format!(
            "{}, {}, δ = {}, CFL {}{skin}",
            self.kernel,
            self.integrator,
            sig_trim(self.delta, 6),
            sig_trim(self.cfl, 6)
        )
    }

    /// The `--set` overrides of this setting for `case`.
    pub fn sets(&self, case: StudyCase) -> Vec<String> {
        let mut sets = vec![
            format!("resolution.dx={}", sig_trim(case.length() / self.resolution as f64, 8)),
            format!("time.end={}", sig_trim(case.end_time(), 8)),
            format!("time.cfl={}", sig_trim(self.cfl, 6)),
            format!("numerics.kernel={}", self.kernel),
            format!("numerics.integrator={}", self.integrator),
            format!("numerics.density_diffusion={}", sig_trim(self.delta, 6)),
        ];
        if self.skin > 0.0 {
            sets.push(format!("numerics.neighbour_skin={}", sig_trim(self.skin, 6)));
        }
        sets
    }
}

/// Why a `--grid` entry was refused; each message starts with `--grid ENTRY:`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// No `=` in the entry.
    #[error("--grid {entry}: expected KEY=V1,V2 (e.g. res=10,20,40)")]
    NoEquals {
        /// The entry as given.
        entry: String,
    },
    /// Nothing after `=`.
    #[error("--grid {entry}: no values after `=`")]
    NoValues {
        /// The entry as given.
        entry: String,
    },
    /// A knob that is not one of the grid's.
    #[error("--grid {entry}: unknown knob `{knob}` (expected res, kernel, integrator, delta, cfl, skin)")]
    UnknownKnob {
        /// The entry as given.
        entry: String,
        /// The key before `=`.
        knob: String,
    },
    /// A resolution that is not an integer ≥ 2.
    #[error("--grid {entry}: `{value}` is not a resolution (an integer ≥ 2)")]
    NotAResolution {
        /// The entry as given.
        entry: String,
        /// The value refused.
        value: String,
    },
    /// A number knob's value that does not parse.
    #[error("--grid {entry}: `{value}` is not a number")]
    NotANumber {
        /// The entry as given.
        entry: String,
        /// The value refused.
        value: String,
        /// The parser's error.
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A number outside the knob's interval.
    #[error("--grid {entry}: {what} {value} is outside {interval}")]
    OutOfRange {
        /// The entry as given.
        entry: String,
        /// The knob as the message names it (`δ =`, `CFL`, `skin`).
        what: &'static str,
        /// The value refused.
        value: f64,
        /// The allowed interval, e.g. `(0, 1]`.
        interval: &'static str,
    },
    /// A kernel or integrator name that is not known.
    #[error("--grid {entry}: `{value}` is not one of {}", allowed.join(", "))]
    NotOneOf {
        /// The entry as given.
        entry: String,
        /// The value refused.
        value: String,
        /// The names accepted.
        allowed: &'static [&'static str],
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_parses_and_combines() {
        let g = Grid::parse(&[
            "res=40,10,20".into(),
            "kernel=cubicspline,WendlandC2".into(),
            "integrator=Symplectic".into(),
            "delta=0,0.1".into(),
        ])
        .unwrap();
        assert_eq!(g.resolutions, vec![10, 20, 40]);
        assert_eq!(g.kernels, vec!["CubicSpline", "WendlandC2"]);
        let s = g.settings();
        assert_eq!(s.len(), 3 * 2 * 2);
        assert_eq!(s[0].resolution, 10);
        assert_eq!(s[11].resolution, 40);
        assert_eq!(
            s[1].sets(StudyCase::DamBreak),
            vec![
                "resolution.dx=0.0146",
                "time.end=0.22428502",
                "time.cfl=0.25",
                "numerics.kernel=CubicSpline",
                "numerics.integrator=Symplectic",
                "numerics.density_diffusion=0.1"
            ]
        );
        assert_eq!(
            Grid::parse(&["kernel=Gauss".into()]).unwrap_err().to_string(),
            "--grid kernel=Gauss: `Gauss` is not one of CubicSpline, WendlandC2"
        );
        assert_eq!(
            Grid::parse(&["h=1.3".into()]).unwrap_err().to_string(),
            "--grid h=1.3: unknown knob `h` (expected res, kernel, integrator, delta, cfl, skin)"
        );
        assert!(Grid::parse(&["delta=2".into()]).is_err());
        assert!(Grid::parse(&["res=1".into()]).is_err());
    }

    #[test]
    fn grid_errors_keep_their_messages() {
        let err = |e: &str| Grid::parse(&[e.to_string()]).unwrap_err().to_string();
        assert_eq!(err("res"), "--grid res: expected KEY=V1,V2 (e.g. res=10,20,40)");
        assert_eq!(err("res=,"), "--grid res=,: no values after `=`");
        assert_eq!(err("res=10,1"), "--grid res=10,1: `1` is not a resolution (an integer ≥ 2)");
        assert_eq!(err("cfl=0.2,x"), "--grid cfl=0.2,x: `x` is not a number");
        assert_eq!(err("delta=2"), "--grid delta=2: δ = 2 is outside [0, 1]");
        assert_eq!(err("cfl=1.5"), "--grid cfl=1.5: CFL 1.5 is outside (0, 1]");
        assert_eq!(err("skin=-0.1"), "--grid skin=-0.1: skin -0.1 is outside [0, 1]");
        let e = Grid::parse(&["cfl=x".into()]).unwrap_err();
        assert!(std::error::Error::source(&e).is_some(), "the parse error is the cause");
    }
}
