//! Dotted-path overrides, `--set PATH=VALUE`.
//!
//! The scenario is written to RON, read into a small syntax tree that keeps
//! struct, tuple, list, map and enum-variant structure, the value at `PATH`
//! is replaced by `VALUE` (itself RON), and the result is parsed back into a
//! [`Scenario`]. Working on RON rather than JSON keeps non-finite numbers,
//! newtype variants such as `Fixed(1480.0)` and `None` intact.
//!
//! The seams: `path` splits `PATH` into keys, `parse` reads RON text into the syntax tree
//! of `tree`, and `set` walks the keys down the tree (naming the known fields or entries
//! when a key matches none) and puts the value in place.

mod parse;
mod path;
mod set;
mod tree;

use crate::error::ScenarioError;
use crate::load::{ron_options, to_ron_compact};
use crate::schema::Scenario;
use parse::parse_value;
use path::split_path;
use set::set_at;
use tree::Node;

/// Applies `overrides` (each `PATH=VALUE`) in order.
///
/// # Errors
/// [`ScenarioError::Override`] for the first override that cannot be
/// applied.
pub fn apply_overrides(mut scenario: Scenario, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    for o in overrides {
        apply_override(&mut scenario, o)?;
    }
    Ok(scenario)
}

/// Applies one override `PATH=VALUE` to `scenario`; on error `scenario` is
/// left unchanged.
///
/// `PATH` is dotted: `time.end`, `materials.water.viscosity`,
/// `bodies.0.velocity` (or `bodies[0].velocity`), `gravity.1` (or
/// `gravity.y`), `walls.1.model.Particles.layers`. An enum's variant name
/// may be omitted (`materials.water.viscosity` reaches into
/// `Water(...)`). `VALUE` is RON: `0.5`, `(1.0, 2.0)`, `WendlandC2`,
/// `"name"`, `true`, `None`; a bare word given for a text field is taken as
/// text. An optional field that is absent (`None`) can be set, a new
/// material added (`materials.sand=Soil(...)`) and an element appended to a
/// list by giving the next index (`probes.4=Pressure(name: "p", at: (0.5, 0.1))`).
///
/// # Errors
/// [`ScenarioError::Override`] when `=` is missing, the path names no
/// field, or the value is not valid RON or has the wrong type.
pub fn apply_override(scenario: &mut Scenario, set: &str) -> Result<(), ScenarioError> {
    let err = |message: String| ScenarioError::Override { set: set.to_string(), message };
    let Some((path, value)) = set.split_once('=') else {
        return Err(err("expected PATH=VALUE, e.g. --set time.end=2.0 (no `=` found)".to_string()));
    };
    let path = path.trim();
    let value = value.trim();
    let keys = split_path(path).map_err(err)?;
    if value.is_empty() {
        return Err(err(format!("no value after `=` for `{path}`")));
    }
    let new_value = parse_value(value).map_err(|m| err(format!("`{value}` is not valid RON: {m}")))?;

    let text = to_ron_compact(scenario);
    let mut tree = parse_value(&text).map_err(|m| {
        err(format!("internal error: cannot read back the scenario ({m}); please report this"))
    })?;
    let (before, value_text, after) = {
        let target = set_at(&mut tree, &keys, new_value).map_err(err)?;
        let mut value_text = String::new();
        target.print(&mut value_text);
        *target = Node::Atom(MARK.to_string());
        let mut out = String::new();
        tree.print(&mut out);
        let Some((before, after)) = out.split_once(MARK) else {
            return Err(err("internal error: lost the value; please report this".into()));
        };
        (before.to_string(), value_text, after.to_string())
    };
    let out = format!("{before}{value_text}{after}");
    let updated = ron_options().from_str::<Scenario>(&out).map_err(|e| {
        // Where in the value RON gave up, if it did so inside the value.
        let at = char_offset(&out, e.position.line, e.position.col);
        let start = before.chars().count();
        let len = value_text.chars().count();
        let place = if at > start && at < start + len {
            let rest: String = value_text.chars().skip(at - start).collect();
            format!(" (stopped at `{rest}`)")
        } else {
            String::new()
        };
        err(format!("cannot use `{value}` for `{path}`: {}{place}", e.code))
    })?;
    *scenario = updated;
    Ok(())
}

/// Placeholder for the new value while the text around it is printed.
const MARK: &str = "\u{0}terrasph-set\u{0}";

/// 0-based char offset of a 1-based (line, column) position in `text`.
fn char_offset(text: &str, line: usize, col: usize) -> usize {
    let mut offset = 0;
    let mut cur_line = 1;
    for c in text.chars() {
        if cur_line == line {
            break;
        }
        offset += 1;
        if c == '\n' {
            cur_line += 1;
        }
    }
    offset + col.saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn char_offsets_count_lines_from_one() {
        assert_eq!(char_offset("abc", 1, 1), 0);
        assert_eq!(char_offset("abc", 1, 3), 2);
        assert_eq!(char_offset("ab\ncd", 2, 2), 4);
        assert_eq!(char_offset("é\nx", 2, 1), 2, "chars, not bytes");
    }
}
