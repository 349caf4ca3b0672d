//! The cases a study can run, what each measures, and their constants.

use serde::Serialize;

use crate::{dam_break, poiseuille};

/// A case the study can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyCase {
    /// Dam-break surge front (`dam_break.ron`), resolution L/dx with L = 0.146 m.
    DamBreak,
    /// Still-water pressure (`hydrostatic.ron`), resolution H/dx with H = 1 m.
    StillWater,
    /// Poiseuille profile (`poiseuille.ron`), resolution = particles across the channel.
    Poiseuille,
    /// Granular column-collapse run-out (`column_collapse.ron`), resolution H₀/dx, H₀ = 0.1 m.
    ColumnCollapse,
}

impl StudyCase {
    /// Every case.
    pub const ALL: [StudyCase; 4] =
        [StudyCase::DamBreak, StudyCase::StillWater, StudyCase::Poiseuille, StudyCase::ColumnCollapse];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "dam-break",
            StudyCase::StillWater => "still-water",
            StudyCase::Poiseuille => "poiseuille",
            StudyCase::ColumnCollapse => "column-collapse",
        }
    }

    /// Every command-line name.
    pub fn names() -> Vec<&'static str> {
        StudyCase::ALL.iter().map(|c| c.name()).collect()
    }

    pub(super) fn scenario(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "dam_break.ron",
            StudyCase::StillWater => "hydrostatic.ron",
            StudyCase::Poiseuille => "poiseuille.ron",
            StudyCase::ColumnCollapse => "column_collapse.ron",
        }
    }

    /// The length the resolution divides \[m\]: dx = length / resolution.
    pub fn length(self) -> f64 {
        match self {
            StudyCase::DamBreak => dam_break::L,
            StudyCase::StillWater => 1.0,
            StudyCase::Poiseuille => poiseuille::WIDTH,
            StudyCase::ColumnCollapse => COLUMN_H0,
        }
    }

    /// What the resolution counts, for the table header.
    pub(super) fn resolution_name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "L/dx",
            StudyCase::StillWater => "H/dx",
            StudyCase::Poiseuille => "L/dx (across)",
            StudyCase::ColumnCollapse => "H₀/dx",
        }
    }

    /// Simulated end time \[s\].
    pub fn end_time(self) -> f64 {
        match self {
            StudyCase::DamBreak => STUDY_T_END / dam_break::time_scale(),
            StudyCase::StillWater => 1.0,
            StudyCase::Poiseuille => poiseuille::T_END,
            StudyCase::ColumnCollapse => 1.0,
        }
    }

    /// The observable's components, in order.
    pub fn observables(self) -> Vec<String> {
        match self {
            StudyCase::DamBreak => dam_break::T_CHECK.iter().map(|t| format!("Z(T = {t})")).collect(),
            StudyCase::StillWater => vec!["p_mid [Pa]".into(), "p_bottom [Pa]".into()],
            StudyCase::Poiseuille => {
                vec!["u(L/4) [m/s]".into(), "u(L/2) [m/s]".into(), "u(3L/4) [m/s]".into()]
            }
            StudyCase::ColumnCollapse => vec!["(L∞ − L₀)/L₀".into(), "H_wall/H₀".into()],
        }
    }

    /// What "experiment" means for the case.
    pub(super) fn reference_name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "Koshizuka & Oka (1996)",
            StudyCase::StillWater => "hydrostatic p = ρ₀ g (H − y)",
            StudyCase::Poiseuille => "analytic u = F/(2ν) y (L − y)",
            StudyCase::ColumnCollapse => "experiment: full height kept at the wall (H_wall = H₀)",
        }
    }
}

impl std::fmt::Display for StudyCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for StudyCase {
    type Err = UnknownStudyCase;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        StudyCase::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| UnknownStudyCase { name: s.to_string() })
    }
}

/// A name that is no [`StudyCase`]'s.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown study case `{name}` (expected one of: {})", StudyCase::names().join(", "))]
pub struct UnknownStudyCase {
    /// The name given.
    pub name: String,
}

/// The dam-break study runs to T = 2.6, just past the last check time T = 2.5.
pub const STUDY_T_END: f64 = 2.6;

/// Column height H₀ of `column_collapse.ron` \[m\].
pub const COLUMN_H0: f64 = 0.1;
/// Column length L₀ of `column_collapse.ron` \[m\].
pub const COLUMN_L0: f64 = 0.2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_names_round_trip() {
        for case in StudyCase::ALL {
            assert_eq!(case.name().parse::<StudyCase>(), Ok(case));
            assert_eq!(case.to_string(), case.name());
            assert!(!case.observables().is_empty() && case.length() > 0.0 && case.end_time() > 0.0);
        }
        assert_eq!(
            "dambreak".parse::<StudyCase>().unwrap_err().to_string(),
            "unknown study case `dambreak` (expected one of: dam-break, still-water, poiseuille, column-collapse)"
        );
    }
}
