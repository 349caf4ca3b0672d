//! Reading and writing scenario files.

use std::path::Path;

use ron::extensions::Extensions;

use crate::error::ScenarioError;
use crate::schema::Scenario;
use crate::validate::validate;

/// RON extensions always enabled when reading a scenario, so files need no
/// `#![enable(...)]` line: `implicit_some` (write `dt_max: 0.001` rather
/// than `dt_max: Some(0.001)`) and `unwrap_variant_newtypes` (write
/// `Water(density: 1000.0)` rather than `Water((density: 1000.0))`).
pub const EXTENSIONS: Extensions = Extensions::IMPLICIT_SOME.union(Extensions::UNWRAP_VARIANT_NEWTYPES);

/// The RON parser options used for scenarios (with [`EXTENSIONS`]).
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(EXTENSIONS)
}

/// Reads, parses, overrides and validates the scenario file at `path`.
///
/// `overrides` are `PATH=VALUE` strings as given to `--set` (see
/// [`crate::apply_override`]); they are applied in order after parsing and
/// before validation.
///
/// # Errors
/// [`ScenarioError::Read`] when the file cannot be read,
/// [`ScenarioError::Parse`] for a syntax error, an unknown field or a value
/// of the wrong type (with `file:line:column`),
/// [`ScenarioError::Override`] for a bad override, and
/// [`ScenarioError::Invalid`] listing every validation problem.
///
/// A relative path in the scenario (a mesh wall's `file`) is taken from the folder of `path`
/// and replaced by that path, so the scenario a run records finds it from anywhere.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ScenarioError::Read { path: path.to_path_buf(), source })?;
    let folder = path.parent().unwrap_or(Path::new(""));
    load_in(&text, &path.display().to_string(), overrides, folder)
}

/// Relative file paths of the scenario (mesh walls' `file`) made relative to `folder`, and
/// absolute when `folder` can be resolved (a path that names no file is left for validation
/// to report).
fn resolve_files(s: &mut Scenario, folder: &Path) {
    for w in &mut s.walls {
        if let Some(crate::WallSurface::Mesh { file, .. }) = &mut w.surface
            && Path::new(file.as_str()).is_relative()
        {
            let joined = folder.join(file.as_str());
            let absolute = std::path::absolute(&joined).unwrap_or(joined);
            *file = absolute.display().to_string();
        }
    }
}

/// Like [`load`], for a scenario already in memory; `source_name` labels
/// the text in messages (usually the file name).
///
/// # Errors
/// As [`load`], except [`ScenarioError::Read`].
/// Relative file paths (a mesh wall's `file`) are taken from the current folder.
pub fn load_str(text: &str, source_name: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    load_in(text, source_name, overrides, Path::new(""))
}

/// [`load_str`] with relative file paths taken from `folder`.
fn load_in(
    text: &str,
    source_name: &str,
    overrides: &[String],
    folder: &Path,
) -> Result<Scenario, ScenarioError> {
    let mut scenario = parse_str(text, source_name)?;
    // A preset replaces the knobs it names where it appears: in the file before any
    // override, in `--set numerics.preset=...` at that place in the sequence.
    crate::preset::apply_preset(&mut scenario);
    for set in overrides {
        crate::overrides::apply_override(&mut scenario, set)?;
        if crate::preset::sets_preset(set) {
            crate::preset::apply_preset(&mut scenario);
        }
    }
    resolve_files(&mut scenario, folder);
    validate(&scenario)
        .map_err(|problems| ScenarioError::Invalid { source_name: source_name.to_string(), problems })?;
    Ok(scenario)
}

/// Parses scenario text without validating it; `source_name` labels the
/// text in messages.
///
/// # Errors
/// [`ScenarioError::Parse`] with the line and column of the first error.
pub fn parse_str(text: &str, source_name: &str) -> Result<Scenario, ScenarioError> {
    let mut scenario = ron_options().from_str::<Scenario>(text).map_err(|e| ScenarioError::Parse {
        source_name: source_name.to_string(),
        line: e.position.line,
        column: e.position.col,
        message: e.code.to_string(),
    })?;
    lift_defaults(&mut scenario);
    Ok(scenario)
}

/// In a 3D scene, the vectors a file may leave at their 2D default take three components:
/// gravity `(0, -9.81)` becomes `(0, -9.81, 0)` and a body's zero velocity `(0, 0, 0)`. A
/// vector written with two components that differs from those defaults stays as written (and
/// validation reports it).
fn lift_defaults(s: &mut Scenario) {
    if s.dimensions != 3 {
        return;
    }
    if s.gravity == crate::schema::default_gravity() {
        s.gravity = crate::Xyz::new(0.0, -crate::STANDARD_GRAVITY, 0.0);
    }
    for b in &mut s.bodies {
        if b.velocity == crate::Xyz::default() {
            b.velocity = crate::Xyz::new(0.0, 0.0, 0.0);
        }
    }
}

/// The scenario as pretty RON that [`parse_str`] reads back to an equal
/// scenario; every field is written, defaults included, so the output
/// records the fully resolved set-up. The text starts with
/// `#![enable(implicit_some)]` and `#![enable(unwrap_variant_newtypes)]`
/// lines so that any RON reader can read it.
pub fn to_ron_string(scenario: &Scenario) -> String {
    let config = ron::ser::PrettyConfig::new()
        .struct_names(false)
        .separate_tuple_members(false)
        .extensions(EXTENSIONS);
    match ron::ser::to_string_pretty(scenario, config) {
        Ok(s) => s,
        // Serialising plain data to a String cannot fail; keep a usable
        // fallback rather than panicking.
        Err(e) => format!("// cannot serialise the scenario: {e}\n"),
    }
}

/// The scenario as compact single-line RON (no `#![enable]` header; read it
/// back with [`ron_options`]).
pub(crate) fn to_ron_compact(scenario: &Scenario) -> String {
    ron_options().to_string(scenario).unwrap_or_else(|e| format!("// cannot serialise the scenario: {e}\n"))
}
