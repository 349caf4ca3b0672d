//! Numerical presets (`numerics.preset`, `terrasph run --preset`) and the integrator knob.


use crate::common::*;
use terrasph_scenario::*;

fn load(text: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_str(text, "minimal.ron", &sets).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_integrator_is_read_and_set() {
    let s = load(&minimal_text(), &[]);
    assert_eq!(s.numerics.integrator, Integrator::LeapFrog);
    let s = load(&minimal_text(), &["numerics.integrator=Symplectic"]);
    assert_eq!(s.numerics.integrator, Integrator::Symplectic);
    let e = load_str(&minimal_text(), "minimal.ron", &["numerics.integrator=Euler".into()]).unwrap_err();
    assert!(e.to_string().contains("numerics.integrator=Euler"), "{e}");
}

#[test]
fn a_preset_in_the_file_replaces_the_knobs_and_set_applies_on_top() {
    let text = minimal_text().replace("density: Continuity,", "density: Continuity, preset: Accurate,");
    let s = load(&text, &[]);
    assert_eq!(s.numerics, Preset::Accurate.numerics());
    assert_eq!((s.numerics.kernel, s.numerics.density_diffusion), (KernelKind::WendlandC2, 0.1));
    // a later --set wins over the preset
    let s = load(&text, &["numerics.kernel=CubicSpline", "numerics.integrator=Symplectic"]);
    assert_eq!(s.numerics.kernel, KernelKind::CubicSpline);
    assert_eq!(s.numerics.integrator, Integrator::Symplectic);
    assert_eq!(s.numerics.density_diffusion, 0.1);
}

#[test]
fn a_preset_by_set_applies_where_it_stands() {
    let s = load(&minimal_text(), &["numerics.density_diffusion=0.3", "numerics.preset=Fast"]);
    assert_eq!(s.numerics, Preset::Fast.numerics());
    let s = load(&minimal_text(), &["numerics.preset=Balanced", "numerics.density_diffusion=0.3"]);
    assert_eq!(s.numerics.density_diffusion, 0.3);
    assert_eq!(s.numerics.kernel, Preset::Balanced.numerics().kernel);
    // presets set dx from the smallest body extent, and leave the time control alone
    let base = load(&minimal_text(), &[]);
    let smallest = base
        .bodies
        .iter()
        .map(|b| {
            let ((x0, y0), (x1, y1)) = shape_bounds(&b.shape);
            (x1 - x0).min(y1 - y0)
        })
        .fold(f64::INFINITY, f64::min);
    for (p, across) in Preset::ALL.into_iter().zip([14.0, 28.0, 40.0]) {
        let s = load(&minimal_text(), &[&format!("numerics.preset={p:?}")]);
        assert_eq!(s.resolution.dx, smallest / across, "{p}");
        assert_eq!(s.resolution.h_over_dx, base.resolution.h_over_dx);
        assert_eq!(s.time, base.time);
        // a later --set of the spacing wins
        let s = load(&minimal_text(), &[&format!("numerics.preset={p:?}"), "resolution.dx=0.05"]);
        assert_eq!(s.resolution.dx, 0.05);
    }
}
