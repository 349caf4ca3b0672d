//! The wall particles' fluid rows (`ground::boundary_rows`, kept with the neighbour list): each
//! row is the wall particle's list row without its boundary particles, in the list's order,
//! derived again at every rebuild of the list; a wall particle whose row is empty has no
//! fluid particle within 2h, so the Newtonian stress may give it τ = 0 without a sum (no pair
//! reads it).

use crate::common;

use glam::DVec2;
use terrasph::engine::ground::boundary_rows::BoundaryFluidRows;
use terrasph::engine::*;

/// Step `file` `steps` times, checking the rows against the list after every step; returns
/// (wall particle-steps that see fluid, that see none, list builds).
fn check_rows(file: &str, sets: &[&str], steps: usize) -> (usize, usize, u64) {
    let mut sim = common::build(file, sets);
    let h = sim.world.resource::<SimConfig<DVec2>>().h;
    let viscous = sim.world.resource::<ParticleCache<DVec2>>().carry_stress;
    let (mut seeing, mut blind) = (0, 0);
    for _ in 0..steps {
        sim.step().unwrap();
        let cache = sim.world.resource::<ParticleCache<DVec2>>();
        let rows = sim.world.resource::<BoundaryFluidRows>();
        assert!(rows.is_current(cache), "{file}: rows not derived from this step's list");
        let boundary = |f: usize| cache.materials[cache.mat[f] as usize].boundary;
        // a slot that is not a wall particle has no row
        assert!((0..cache.len()).filter(|&f| !boundary(f)).all(|f| rows.row(f).is_empty()), "{file}");
        for &w in &cache.boundary {
            let w = w as usize;
            let mut want = Vec::new();
            cache.neighbours.for_each(w, |f| {
                if !boundary(f) {
                    want.push(f as u32);
                }
            });
            assert_eq!(rows.row(w), &want[..], "{file}: row of wall slot {w}");
            assert_eq!(rows.sees_fluid(w), !want.is_empty());
            if want.is_empty() {
                blind += 1;
                // no fluid particle within 2h (brute force over the whole cache)
                for f in (0..cache.len()).filter(|&f| !boundary(f)) {
                    let r = (cache.pos[w] - cache.pos[f]).length();
                    assert!(r >= 2.0 * h, "{file}: wall slot {w} sees no fluid, but slot {f} is {r} m away");
                }
                if viscous {
                    assert_eq!(cache.stress[w], terrasph::core::SymTensor::ZERO, "{file}: τ of a blind wall");
                }
            } else {
                seeing += 1;
            }
        }
    }
    let builds = sim.world.resource::<ParticleCache<DVec2>>().neighbours.builds();
    (seeing, blind, builds)
}

#[test]
fn wall_rows_are_the_list_rows_without_walls_and_a_blind_wall_has_no_fluid_in_reach() {
    // the dam break moves: the list is rebuilt (skin 0.1) and the rows with it
    let (seeing, blind, builds) = check_rows("dam_break.ron", &["resolution.dx=0.0146"], 150);
    eprintln!("dam break: {seeing} seeing, {blind} blind wall particle-steps, {builds} list builds");
    assert!(seeing > 0 && blind > 0 && builds > 2, "{seeing} {blind} {builds}");
    // viscous still water (the Newtonian stress runs on the walls), rebuilt every step
    let sets = ["resolution.dx=0.04", "numerics.neighbour_skin=0"];
    let (seeing, blind, builds) = check_rows("hydrostatic.ron", &sets, 20);
    eprintln!("still water: {seeing} seeing, {blind} blind wall particle-steps, {builds} list builds");
    assert!(seeing > 0 && blind > 0 && builds >= 20, "{seeing} {blind} {builds}");
}
