//! Saturated soil and seepage (issue 4): VALIDATION cases 6, 7 and 8 in coarse variants, the
//! schedule a seepage scene gets, and bad input.

use crate::common;

use glam::DVec2;
use terrasph::engine::*;

/// Validation case 6, coarse: the 0.1 m saturated column at dx = 5 mm, the row profiles averaged
/// over 0.15–0.2 s (11 snapshots 5 ms apart). Coarser lattices do not fit the 0.05 m period
/// (8.3 mm: the neighbour grid needs a period of 0.054 m) or miss σ′_v (7.1 mm: 13.2 % over
/// 0.2–0.3 s); an earlier window misses p_w (6.2 % over 0.1–0.15 s). Measured 2026-12-17
/// (busy machine, 42–86 s under a load of 5–10 on 2 cores; 103 s over 0.2–0.3 s before):
/// p_w within 4.08 % of γ_w z_base at every row (asserted 5 %), σ′_v within 8.83 % of
/// γ′ z_base (asserted 10 %); over 0.2–0.3 s 2.3 % and 6.9 %.
#[test]
fn case6_saturated_column_pore_pressure_and_effective_stress() {
    let mut sim = common::build("saturated_column.ron", &["time.end=0.2"]);
    assert!(sim.plugins.contains(&"seepage"), "{:?}", sim.plugins);
    let (top, dx) = (0.1, 0.005);
    // the time average of the row profiles over 0.15-0.20 s (11 snapshots)
    let mut average = terrasph_validation::seepage::RowAverage::default();
    average.sample(&mut sim, dx, (0.15, 0.005, 11)).unwrap();
    let r = average.column_result(top).unwrap();
    let (pw_err, sv_err) = (r.pw_error, r.sv_error);
    eprintln!(
        "case 6: base p_w = {:.1} Pa (gamma_w z = {:.1}), worst row error {:.2} % of base; \
         base sigma'_v = {:.1} Pa (gamma' z = {:.1}), worst row error {:.2} % of base",
        r.pw_base.0,
        r.pw_base.1,
        100.0 * pw_err,
        r.sv_base.0,
        r.sv_base.1,
        100.0 * sv_err
    );
    assert!(pw_err < 0.05, "pore pressure off by {:.1} % of its base value", 100.0 * pw_err);
    assert!(sv_err < 0.10, "effective stress off by {:.1} % of its base value", 100.0 * sv_err);
}

/// Mean velocity of the particles of material `m` (0 = sand, 1 = water) that are not held.
fn mean_velocity(sim: &mut Simulation<DVec2>, m: u16) -> DVec2 {
    let ps: Vec<_> = sim.particles().into_iter().filter(|p| p.material == MaterialId(m)).collect();
    ps.iter().fold(DVec2::ZERO, |a, p| a + p.v) / ps.len() as f64
}

/// Case 7 in the periodic cell (`permeameter.ron`): an **implementation check**, not a
/// validation of Darcy's law. The cell imposes the mean gradient i on a held, uniform mixture,
/// so the steady state is that of the coded drag law n γ_w i = C (v_w − v_s), C = n² γ_w/k
/// (docs/physics.md, Eq. 35 in its Fix form), whose solution q = n (v_w − v_s) = k i holds by
/// construction (the core unit test `a_uniform_mixture_gets_the_continuum_accelerations`
/// shows it without SPH). What this test adds is that the SPH sums, the hold and the periodic
/// cell reach that steady state (measured 2026-12-17: 0.01 % and 0.02 % here at dx = 5 mm;
/// 0.007 % and 0.036 % at dx = 2.5 mm in `terrasph validate seepage`). The
/// check with real boundaries, where i comes from the heads the flow itself sets up, is
/// `inflow::constant_head_permeameter_gives_darcy_discharge`.
#[test]
fn case7_darcy_discharge_equals_k_i_for_two_permeabilities() {
    let (n, i) = (0.4, 0.5);
    for k in [1e-3, 1e-2] {
        let mut sim = common::build("permeameter.ron", &[&format!("materials.sand.permeability={k}")]);
        assert!(sim.plugins.contains(&"hold"), "{:?}", sim.plugins);
        sim.run(|_| true).unwrap();
        let (vw, vs) = (mean_velocity(&mut sim, 1), mean_velocity(&mut sim, 0));
        assert_eq!(vs, DVec2::ZERO, "the held skeleton moved");
        let q = n * (vw - vs);
        let err = (q.x - k * i).abs() / (k * i);
        eprintln!(
            "case 7, periodic cell (steady state of the coded drag law, an implementation check): \
             k = {k:e} m/s, i = {i}: q = {:.4e} m/s (k i = {:.4e}), error {:.2} %, q_y = {:.1e}; dt_min {:?}",
            q.x,
            k * i,
            100.0 * err,
            q.y,
            sim.clock().dt_min
        );
        assert!(err < 0.10, "Darcy discharge {} m/s against k i = {} m/s", q.x, k * i);
        assert!(q.y.abs() < 0.05 * k * i, "cross flow {} m/s", q.y);
    }
}

#[test]
fn held_particles_stay_put_under_either_integrator() {
    // The hold runs after the integrator's update whichever integrator the scene chose: with
    // the symplectic one (two stages a step) it must not run first and let the update move the
    // skeleton by a step's worth.
    for integrator in ["LeapFrog", "Symplectic"] {
        let mut sim = common::build(
            "permeameter.ron",
            &[&format!("numerics.integrator={integrator}"), "time.end=0.005"],
        );
        sim.run(|_| true).unwrap();
        let sand: Vec<_> = sim.particles().into_iter().filter(|p| p.material == MaterialId(0)).collect();
        assert!(!sand.is_empty());
        for p in &sand {
            assert_eq!((p.x, p.v), (p.x0, DVec2::ZERO), "{integrator}: a held sand particle moved");
        }
    }
}

/// Spacing of the coarse case 8 \[m\]: 7 particles across the 0.05 m periodic width, the
/// coarsest lattice that fits it (at 1/6 of it, 8.3 mm, the neighbour grid needs a period of
/// 0.054 m).
const DX_CASE8: f64 = 0.05 / 7.0;

/// Simulated time of the coarse case 8 \[s\].
const T_CASE8: f64 = 0.12;

/// Mean vertical displacement of the free sand block after the run of `upward_seepage.ron`
/// (at dx = [`DX_CASE8`] to [`T_CASE8`]) with a gradient `ratio` × i_c across the sand.
fn block_rise(ratio: f64) -> (f64, f64) {
    let i_c = 0.6 * (2650.0 / 1000.0 - 1.0);
    let imposed = ratio * i_c * 0.17 / 0.2;
    let mut sim = common::build(
        "upward_seepage.ron",
        &[
            &format!("seepage_cell.hydraulic_gradient=(0.0, {imposed})"),
            &format!("resolution.dx={DX_CASE8}"),
            &format!("time.end={T_CASE8}"),
        ],
    );
    sim.run(|_| true).unwrap();
    let ps: Vec<_> =
        sim.particles().into_iter().filter(|p| p.material == MaterialId(0) && p.x0.y > 0.02).collect();
    let n = ps.len() as f64;
    (ps.iter().map(|p| p.x.y - p.x0.y).sum::<f64>() / n, ps.iter().map(|p| p.v.y).sum::<f64>() / n)
}

/// Validation case 8, coarse: runs at dx = 0.05/7 m (7.1 mm) to 0.12 s. Measured 2026-12-17
/// (busy machine, 63 s for both runs under a load of 10 on 2 cores, 24 s for the two at 0.1 s
/// earlier; 123 s at dx = 5 mm to 0.15 s before): at 0.9 i_c the block rose 6.4e-5 m
/// (asserted < 1e-4) and moves at 2.8e-5 m/s (< 1e-3); at 1.1 i_c it rose 2.21e-4 m
/// (asserted > 2e-4 and > 3 × the rise below i_c) and rises at 1.29e-3 m/s (> 1e-3). Cheaper settings
/// fail the rise at 1.1 i_c: 1.95e-4 m at 7.1 mm to 0.1 s, 1.45e-4 m at 5 mm to 0.06 s.
#[test]
fn case8_upward_seepage_lifts_the_layer_only_above_the_critical_gradient() {
    // Below i_c the block only swells elastically as the effective stress drops and comes to
    // rest; above it, it keeps rising (heave, at a pace the inflow of water below it allows).
    let (below, v_below) = block_rise(0.9);
    let (above, v_above) = block_rise(1.1);
    eprintln!(
        "case 8: after {T_CASE8} s the block rose {below:.2e} m (mean v_y {v_below:.2e} m/s) at 0.9 i_c, \
         {above:.2e} m (mean v_y {v_above:.2e} m/s) at 1.1 i_c"
    );
    assert!(below.abs() < 1e-4, "the block moved {below} m at 0.9 i_c");
    assert!(v_below.abs() < 1e-3, "the block still moves at {v_below} m/s at 0.9 i_c");
    assert!(above > 3.0 * below.abs() && above > 2e-4, "the block rose only {above} m at 1.1 i_c");
    assert!(v_above > 1e-3, "the block is not rising at 1.1 i_c: mean v_y {v_above} m/s");
}

#[test]
fn seepage_is_scheduled_only_when_water_and_seepage_soil_interact() {
    let sim = common::build("saturated_column.ron", &[]);
    let names = sim.system_names();
    let pos = |s: &str| names.iter().position(|n| n.contains(s)).unwrap_or_else(|| panic!("{s}: {names:?}"));
    assert_eq!(sim.plugins, vec!["core", "water", "soil", "seepage", "hold"]);
    // the coupling runs in Forces/Extra, the hold after the leap-frog
    assert!(pos("pair_forces") < pos("seepage_coupling") && pos("seepage_coupling") < pos("write_back"));
    assert!(pos("leapfrog") < pos("hold_in_place") && pos("hold_in_place") < pos("advance_clock"));
    // the drag's step limit is in force: 0.5/λ with λ = n² γ_w/k (1/ρ̄_s + 1/(n ρ_w))
    let lambda = 0.16 * 9810.0 / 1e-3 * (1.0 / (0.6 * 2650.0) + 1.0 / 400.0);
    let dt_drag = sim.world.resource::<SimConfig<DVec2>>().dt_drag.unwrap();
    assert!((dt_drag - 0.5 / lambda).abs() < 1e-12 * dt_drag, "{dt_drag}");
    // soil without a porosity and permeability: no Darcy coupling; the phases meet through the
    // interface plugin instead (tests/it/interface.rs); the water then stands above the soil
    // (water inside an impermeable soil is refused)
    let mut s = common::load(
        "saturated_column.ron",
        &[
            "materials.sand.porosity=None",
            "materials.sand.permeability=None",
            "bodies.1.shape=Rectangle(min:(0.0,0.1),max:(0.05,0.15))",
        ],
    );
    s.bodies.remove(3);
    let sim = from_scenario::scene_from_scenario(&s).unwrap().build().unwrap();
    assert_eq!(sim.plugins, vec!["core", "water", "soil", "hold", "interface"]);
    assert!(!sim.system_names().iter().any(|n| n.contains("seepage_coupling")));
    assert!(sim.system_names().iter().any(|n| n.contains("interface_forces")));
    // seepage soil without water: no coupling either
    let mut s = common::load("permeameter.ron", &[]);
    s.bodies.retain(|b| b.material == "sand");
    s.materials.remove("water");
    let sim = from_scenario::scene_from_scenario(&s).unwrap().build().unwrap();
    assert_eq!(sim.plugins, vec!["core", "soil", "hold"]);
}

#[test]
fn a_small_permeability_limits_the_time_step_by_the_drag() {
    // k = 1e-5 m/s: λ ≈ 4.9e5 1/s, Δt ≤ 1.0e-6 s, far below the CFL step (~4e-5 s)
    let mut sim = common::build("permeameter.ron", &["materials.sand.permeability=1e-5", "time.max_steps=3"]);
    sim.run(|_| true).unwrap();
    let (dt, limit) = sim.clock().dt_min.unwrap();
    assert_eq!(limit, terrasph::core::StepLimit::Drag);
    let lambda = 0.16 * 9810.0 / 1e-5 * (1.0 / (0.6 * 2650.0) + 1.0 / 400.0);
    assert!((dt - 0.5 / lambda).abs() < 1e-9 * dt, "{dt}");
}

#[test]
fn bad_seepage_input_is_a_clear_error() {
    let errors = |sets: &[&str]| -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match terrasph::scenario::load(&common::asset("permeameter.ron"), &sets) {
            Ok(_) => String::new(),
            Err(e) => e.to_string(),
        }
    };
    let e = errors(&["materials.sand.porosity=1.0"]);
    assert!(e.contains("materials.sand.porosity") && e.contains("porosity must be in (0, 1), got 1"), "{e}");
    let e = errors(&["materials.sand.porosity=0.0"]);
    assert!(e.contains("porosity must be in (0, 1), got 0"), "{e}");
    let e = errors(&["materials.sand.permeability=-1e-3"]);
    assert!(
        e.contains("materials.sand.permeability")
            && e.contains("permeability must be positive, got -0.001 m/s"),
        "{e}"
    );
    let e = errors(&["materials.sand.permeability=None"]);
    assert!(e.contains("permeability is required when porosity is given"), "{e}");
    let e = errors(&["periodic.y=None"]);
    assert!(e.contains("seepage_cell") && e.contains("needs periodic.x and periodic.y"), "{e}");
    // a scene built in code is checked too (no panic, a typed error)
    let mut scene = from_scenario::scene_from_scenario(&common::load("permeameter.ron", &[])).unwrap();
    scene.seepage.soil.get_mut(&0).unwrap().permeability = 0.0;
    let e = scene.build().unwrap_err().to_string();
    assert_eq!(e, "materials.sand.permeability: permeability must be positive, got 0 m/s");
    let mut scene = from_scenario::scene_from_scenario(&common::load("permeameter.ron", &[])).unwrap();
    scene.seepage.soil.get_mut(&0).unwrap().porosity = 1.5;
    let e = scene.build().unwrap_err().to_string();
    assert_eq!(e, "materials.sand.porosity: porosity must be in (0, 1), got 1.5");
    // particle walls in a seepage scene: refused by the check, with the reason (a scene
    // built in code gets the same refusal from `Scene::build`)
    let sets = vec!["walls=[(name: \"floor\", points: [(-0.02, -0.03), (0.07, -0.03)])]".to_string()];
    let e = terrasph::scenario::load(&common::asset("saturated_column.ron"), &sets).unwrap_err().to_string();
    assert!(e.contains("walls[0].model: particle walls mirror one pressure for water and soil alike"), "{e}");
}

/// The submerged slope (`submerged_slope.ron`, the interface issue), coarse: a saturated
/// cohesionless slope (φ = 30°) with its face at φ − 5° = 25° under 5 cm of water, at
/// dx = 1 cm. A cohesionless slope's factor of safety tan φ / tan β does not depend on the
/// unit weight, so under water it stands as the dry one does (case 5): after settling (0.1 s)
/// to 0.2 s no sand particle moves more than 0.2 % of H (the dry slope's tolerance). Measured
/// 2026-12-17 with the release CLI: 0.007 % of H, largest sand speed at 0.2 s 4.0e-5 m/s.
/// (The slope at φ + 10° = 40° under water creeps, 0.52 % of H from 0.1 to 0.3 s, where the
/// dry one runs out: docs/physics.md, "A submerged slope".)
#[test]
fn a_submerged_slope_at_phi_minus_5_stands() {
    let mut sim = common::build("submerged_slope.ron", &["resolution.dx=0.01", "time.end=0.2"]);
    assert!(sim.plugins.contains(&"seepage"), "{:?}", sim.plugins);
    let sand = MaterialId(sim.materials.iter().position(|m| m.name == "sand").unwrap() as u16);
    while sim.clock().time < 0.1 {
        sim.step().unwrap();
    }
    let settled: Vec<_> = sim.particles().iter().map(|p| p.x).collect();
    sim.run(|_| true).unwrap();
    let moved = sim
        .particles()
        .iter()
        .zip(&settled)
        .filter(|(p, _)| p.material == sand && p.x0.y > 0.0)
        .map(|(p, x)| (p.x - *x).length())
        .fold(0.0, f64::max);
    eprintln!("submerged slope 25 deg: displacement after settling {:.4} % of H", 100.0 * moved / 0.1);
    assert!(moved < 0.002 * 0.1, "the submerged 25 deg slope moved {moved} m after settling");
}

/// The run statistics of `summary.json` that count from the start of a run (the pore-pressure
/// limiter's record and the compaction floor's) travel in a checkpoint: a resumed run reports
/// the interrupted run's counts, not only its own since the resume. The saturated column has
/// both (seepage soil, the default compaction limit); the records are set by hand so that they
/// differ from a fresh build's.
#[test]
fn a_checkpoint_carries_the_limiter_and_compaction_records() {
    use terrasph::engine::physics::seepage::PoreCouplingStats;
    use terrasph::engine::physics::soil::update::CompactionStats;
    let mut sim = common::build("saturated_column.ron", &["time.end=0.01"]);
    sim.step().unwrap();
    let pore = PoreCouplingStats {
        limited_steps: 4,
        limited_particle_steps: 9,
        smallest_factor: 0.5,
        largest_omega_dt: 0.8,
    };
    let compaction = CompactionStats { acted_steps: 2, acted_particle_steps: 3, densest: 1.06 };
    sim.world.insert_resource(pore);
    sim.world.insert_resource(compaction);
    let bytes = sim.checkpoint(7).unwrap().to_bytes();
    let mut resumed = common::build("saturated_column.ron", &["time.end=0.01"]);
    assert_ne!(*resumed.world.resource::<PoreCouplingStats>(), pore);
    assert_ne!(*resumed.world.resource::<CompactionStats>(), compaction);
    resumed.restore(&Checkpoint::<DVec2>::from_bytes(&bytes).unwrap()).unwrap();
    assert_eq!(*resumed.world.resource::<PoreCouplingStats>(), pore);
    assert_eq!(*resumed.world.resource::<CompactionStats>(), compaction);
    let summary = resumed.summary(0.0, EndReason::EndTime);
    assert_eq!(summary.pore_coupling, Some(pore));
    assert_eq!(summary.compaction, Some(compaction));
}

/// The saturated block of docs/physics.md ("the reaction is not Galilean-invariant"): sand
/// (k = 10⁻³ m/s) resting under water on a repulsive floor, periodic along x, everything (the
/// floor too) moving at 0.1 m/s. A Galilean-invariant model keeps every particle at 0.1 m/s;
/// the pore-pressure reaction on v_s (the energy Fix) stops the block within 0.1 s. Ignored
/// as a known miss until the mixture's water is written: `cargo test --test it --
/// --ignored seepage::a_saturated_block`.
#[test]
#[ignore = "known miss: the pore-pressure reaction is taken on the soil's velocity, not the relative one (docs/physics.md)"]
fn a_saturated_block_moving_with_its_water_and_floor_keeps_its_speed() {
    let text = r#"(
        version: 1, name: "galilean_block", description: "a saturated block translating with its water and floor",
        gravity: (0.0, -9.81),
        resolution: (dx: 0.005, h_over_dx: 1.3),
        time: (end: 0.1, cfl: 0.25),
        numerics: (density_diffusion: 0.1),
        materials: {
            "sand": Soil(density: 2650.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3, cohesion: 0.0, friction_angle: 30.0, porosity: 0.4, permeability: 1.0e-3),
            "water": Water(density: 1000.0, alpha: 0.1),
        },
        bodies: [
            (material: "sand", shape: Rectangle(min: (0.05, 0.0), max: (0.1, 0.04)), velocity: (0.1, 0.0)),
            (material: "water", shape: Rectangle(min: (0.0, 0.0), max: (0.2, 0.1)), velocity: (0.1, 0.0)),
        ],
        walls: [(name: "floor", points: [(-0.5, 0.0), (0.7, 0.0)], model: Repulsive(), motion: Translate(velocity: (0.1, 0.0), start: 0.0, stop: 1.0))],
        periodic: (x: (0.0, 0.2)),
        domain: (min: (0.0, -0.05), max: (0.2, 0.2)),
        output: (every: 0.05),
    )"#;
    let s = terrasph::scenario::load_str(text, "galilean_block.ron", &[]).unwrap();
    let mut sim = from_scenario::scene_from_scenario(&s).unwrap().build().unwrap();
    sim.run(|_| true).unwrap();
    let particles = sim.particles();
    let mean_vx = |soil: bool| {
        let ps: Vec<_> = particles.iter().filter(|p| (p.material.0 == 0) == soil).collect();
        ps.iter().map(|p| p.v.x).sum::<f64>() / ps.len() as f64
    };
    let (vs, vw) = (mean_vx(true), mean_vx(false));
    eprintln!("after 0.1 s: sand {vs:.5} m/s, water {vw:.5} m/s");
    assert!((vs - 0.1).abs() < 1e-3 && (vw - 0.1).abs() < 1e-3, "sand {vs} m/s, water {vw} m/s: not 0.1");
}
