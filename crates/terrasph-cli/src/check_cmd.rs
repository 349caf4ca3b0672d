//! `terrasph check`: load and validate a scenario, then build the scene, as
//! `run` would, without running it. Also home of the loading steps `run`
//! shares.

use std::io::Write as _;
use std::path::Path;

use anyhow::Context as _;
use glam::{DVec2, DVec3};
use terrasph_engine::from_scenario::scene_of;
use terrasph_engine::{Scene, SceneDimension, Simulation};
use terrasph_scenario::Scenario;

use crate::cli::{CheckArgs, ScenarioArgs};
use crate::error::CliError;

/// Reads, overrides and validates the scenario. The error lists every
/// problem found (see [`terrasph_scenario::ScenarioError`]).
pub fn load_scenario(args: &ScenarioArgs) -> Result<Scenario, CliError> {
    terrasph_scenario::load(&args.scenario, &args.overrides()).map_err(CliError::bad_input)
}

/// A scene dimension the command line runs: 2D (`DVec2`) or 3D (`DVec3`), with what differs
/// between them here (the plugin sections are read in 2D only).
pub trait CliDimension: SceneDimension {
    /// Reads the scenario's plugin sections into the scene. The ones known here: `heat`
    /// (terrasph-heat), 2D only (a 3D file with a section is refused by validation).
    fn apply_sections(scenario: &Scenario, scene: &mut Scene<Self>) -> anyhow::Result<()>;
}

impl CliDimension for DVec2 {
    fn apply_sections(scenario: &Scenario, scene: &mut Scene<DVec2>) -> anyhow::Result<()> {
        let sections = terrasph_heat::register(terrasph_engine::plugin_sections::PluginSections::default());
        Ok(sections.apply(scenario, scene)?)
    }
}

impl CliDimension for DVec3 {
    fn apply_sections(scenario: &Scenario, _: &mut Scene<DVec3>) -> anyhow::Result<()> {
        match scenario.plugins.keys().next() {
            Some(name) => anyhow::bail!("plugins.{name}: plugin sections are read in 2D scenes only for now"),
            None => Ok(()),
        }
    }
}

/// Calls `$body` with `$V` the vector type of the scenario's dimension (`DVec3` for
/// `dimensions: 3`, else `DVec2`).
#[macro_export]
macro_rules! with_dimension {
    ($scenario:expr, $V:ident => $body:expr) => {
        if $scenario.dimensions == 3 {
            type $V = glam::DVec3;
            $body
        } else {
            type $V = glam::DVec2;
            $body
        }
    };
}

/// Converts the scenario into a scene of its dimension `V` and builds the simulation;
/// catches what only the engine sees. Errors read `<file>: <message>`.
pub fn build_simulation<V: CliDimension>(
    path: &Path,
    scenario: &Scenario,
) -> Result<Simulation<V>, CliError> {
    build_share::<V>(path, scenario, None)
}

/// [`build_simulation`], or with `share = Some((rank, ranks))` only that rank's share of the
/// particles ([`terrasph_engine::Scene::build_rank`], for a fresh run over MPI).
pub fn build_share<V: CliDimension>(
    path: &Path,
    scenario: &Scenario,
    share: Option<(usize, usize)>,
) -> Result<Simulation<V>, CliError> {
    let file = || path.display().to_string();
    scene_of::<V>(scenario)
        .map_err(anyhow::Error::from)
        .and_then(|mut scene| {
            V::apply_sections(scenario, &mut scene)?;
            Ok(scene)
        })
        .and_then(|scene| {
            match share {
                Some((rank, ranks)) => scene.build_rank(rank, ranks),
                None => scene.build(),
            }
            .map_err(anyhow::Error::from)
        })
        .with_context(file)
        .map_err(CliError::bad_input)
}

/// Runs `terrasph check`: prints
/// `<file>: ok (N particles, h = ... m, c0 = ... m/s for water)` on stdout (`3D, N
/// particles` for a 3D scene).
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let scenario = load_scenario(&args.scenario)?;
    with_dimension!(scenario, V => check_in::<V>(args, &scenario))
}

fn check_in<V: CliDimension>(args: &CheckArgs, scenario: &Scenario) -> Result<(), CliError> {
    let sim = build_simulation::<V>(&args.scenario.scenario, scenario)?;
    let mut line = format!(
        "{}: ok ({}{} particles, h = {} m",
        args.scenario.scenario.display(),
        if V::DIM == 3 { "3D, " } else { "" },
        sim.particle_count(),
        format_sig(scenario.smoothing_length())
    );
    for m in &sim.materials {
        line.push_str(&format!(", c0 = {} m/s for {}", format_sig(m.c0), m.name));
    }
    line.push(')');
    // A closed stdout (`terrasph check x | head -0`) is not an error of the check.
    let _ = writeln!(std::io::stdout(), "{line}");
    Ok(())
}

/// `x` with four significant digits, without trailing zeros: `0.026`,
/// `44.29`, `1480`; very small or large values in scientific notation
/// (`6.5e-5`).
pub fn format_sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 1e-3 || x.abs() >= 1e7 {
        let s = format!("{x:.3e}");
        return match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        };
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

#[cfg(test)]
mod tests {
    use super::format_sig;

    #[test]
    fn significant_digits() {
        assert_eq!(format_sig(0.026), "0.026");
        assert_eq!(format_sig(0.0260000001), "0.026");
        assert_eq!(format_sig(44.2944), "44.29");
        assert_eq!(format_sig(1480.0), "1480");
        assert_eq!(format_sig(123456.0), "123456");
        assert_eq!(format_sig(0.0), "0");
        assert_eq!(format_sig(0.000065), "6.5e-5");
        assert_eq!(format_sig(2.5e9), "2.5e9");
    }
}
