//! The seepage coupling's pairs (`ground::list_rows`, kept with the neighbour list): a seepage
//! soil particle's row is its list row's water particles, a water particle's row its list
//! row's seepage soil particles, in the list's order, and the rows are derived again when
//! the list is rebuilt (not before).

use crate::common;

use glam::DVec2;
use terrasph::engine::ground::list_rows::ListRows;
use terrasph::engine::seepage::SeepageMaterials;
use terrasph::engine::seepage::coupling::coupled_rows;
use terrasph::engine::*;

#[test]
fn coupled_rows_are_the_list_rows_of_the_other_phase_and_follow_the_list() {
    // the coarse saturated jet: the jet digs and the list is rebuilt (skin 0.1)
    let mut sim = common::build("jet_saturated.ron", &["resolution.dx=0.01", "time.end=0.01"]);
    let mut rows = ListRows::default();
    let (mut checked, mut refreshed, mut pairs) = (0, 0, 0);
    let mut last_builds = 0;
    for step in 0..300 {
        sim.step().unwrap();
        let cache = sim.world.resource::<ParticleCache<DVec2>>();
        let seepage = sim.world.resource::<SeepageMaterials<DVec2>>();
        let builds = cache.neighbours.builds();
        // derived from an older list: stale until refreshed
        assert_eq!(rows.is_current(cache), step > 0 && builds == last_builds, "step {step}");
        if step % 10 != 0 && rows.is_current(cache) {
            continue;
        }
        refreshed += usize::from(!rows.is_current(cache));
        coupled_rows(cache, seepage, &mut rows);
        assert!(rows.is_current(cache));
        last_builds = builds;
        let soil = |i: usize| seepage.soil[cache.mat[i] as usize].is_some();
        let water = |i: usize| seepage.water[cache.mat[i] as usize];
        for i in 0..cache.len() {
            let mut want = Vec::new();
            cache.neighbours.for_each(i, |j| {
                if (soil(i) && water(j)) || (water(i) && soil(j)) {
                    want.push(j as u32);
                }
            });
            assert_eq!(rows.row(i), &want[..], "step {step}: row of slot {i}");
            pairs += want.len();
        }
        checked += 1;
    }
    eprintln!("{checked} steps checked, {refreshed} refreshes after a rebuild, {pairs} pairs seen");
    assert!(checked >= 30 && refreshed >= 2 && pairs > 0, "{checked} {refreshed} {pairs}");
}
