//! A scene described in code: materials, particles, walls, settings. [`Scene::build`] turns
//! it into a [`crate::Simulation`], choosing the plugins the scene needs.
//! Scenario files are converted into a `Scene<DVec2>` by [`crate::from_scenario`].

use crate::ground::config::DensityMode;
use crate::services::probes::Probe;
use terrasph_core::{KernelKind, PeriodicAxis, Vector};

pub use crate::ground::scene_spec::{
    MaterialSpec, ParticleSpec, ParticleWallSpec, RepulsiveWallSpec, SceneParts, SoilSpec, WallMotionSpec,
    WaterSpec,
};

/// Everything a simulation needs.
#[derive(Clone, Debug)]
pub struct Scene<V: Vector> {
    /// Scene name.
    pub name: String,
    /// Particle spacing dx \[m\].
    pub dx: f64,
    /// h / dx \[-\].
    pub h_over_dx: f64,
    /// Kernel.
    pub kernel: KernelKind,
    /// Density by continuity or summation.
    pub density: DensityMode,
    /// Density diffusion δ \[-\], 0 = off.
    pub density_diffusion: f64,
    /// Time integrator.
    pub integrator: crate::ground::config::Integrator,
    /// Gravity \[m/s²\].
    pub gravity: V,
    /// Courant factor \[-\].
    pub cfl: f64,
    /// Verlet skin of the neighbour grid, a fraction of the support 2h \[-\]; 0 = rebuild
    /// every step (see [`crate::cache`]). Default: the file's, 0.
    pub neighbour_skin: f64,
    /// Largest step \[s\].
    pub dt_max: Option<f64>,
    /// Forced step \[s\].
    pub dt_fixed: Option<f64>,
    /// End time \[s\].
    pub end_time: f64,
    /// Step limit.
    pub max_steps: Option<u64>,
    /// Domain box \[m\]; None: the particles' bounding box grown by 10 % and 4h.
    pub domain: Option<(V, V)>,
    /// Periodic axes.
    pub periodic: [Option<PeriodicAxis>; 3],
    /// Materials.
    pub materials: Vec<(String, MaterialSpec)>,
    /// Particles of the bodies.
    pub particles: Vec<ParticleSpec<V>>,
    /// Particle walls.
    pub particle_walls: Vec<ParticleWallSpec<V>>,
    /// Repulsive walls.
    pub repulsive_walls: Vec<RepulsiveWallSpec<V>>,
    /// Probes (wall force probes refer to walls by index: particle walls first, then
    /// repulsive walls, in order).
    pub probes: Vec<Probe<V>>,
    /// Walls that move (default none: every wall fixed).
    pub wall_motions: Vec<WallMotionSpec<V>>,
    /// Saturated soil: porosity and permeability by soil material, held particles, imposed
    /// pore-pressure gradient (the seepage plugin).
    pub seepage: crate::physics::seepage::SeepageSpec<V>,
    /// Nozzles and reservoirs that add water during the run (the inflow plugin).
    pub inflows: Vec<crate::physics::inflow::InflowSpec<V>>,
    /// Outlet boxes where particles leave the run (the inflow plugin).
    pub outlets: Vec<crate::physics::inflow::OutletSpec<V>>,
    /// Plugins of the user's own, built after the built-in ones (see [`Scene::add_plugin`]).
    pub plugins: UserPlugins<V>,
}

/// Plugins added to a scene from outside the engine, in the order they were added.
pub struct UserPlugins<V: Vector>(pub Vec<std::sync::Arc<dyn crate::ground::plugin::SphPlugin<V>>>);

impl<V: Vector> Default for UserPlugins<V> {
    fn default() -> Self {
        UserPlugins(Vec::new())
    }
}

impl<V: Vector> Clone for UserPlugins<V> {
    fn clone(&self) -> Self {
        UserPlugins(self.0.clone())
    }
}

impl<V: Vector> std::fmt::Debug for UserPlugins<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.0.iter().map(|p| p.name())).finish()
    }
}

impl<V: Vector> Scene<V> {
    /// An empty scene with spacing `dx`: cubic spline, h = 1.3 dx, continuity, g = 9.81 m/s²
    /// along −y, CFL 0.25, end at 1 s.
    pub fn new(name: &str, dx: f64) -> Self {
        let mut g = V::ZERO;
        g.set(1, -9.81);
        Scene {
            name: name.to_string(),
            dx,
            h_over_dx: 1.3,
            kernel: KernelKind::CubicSpline,
            density: DensityMode::Continuity,
            density_diffusion: 0.0,
            integrator: crate::ground::config::Integrator::LeapFrog,
            gravity: g,
            cfl: 0.25,
            neighbour_skin: terrasph_scenario::DEFAULT_NEIGHBOUR_SKIN,
            dt_max: None,
            dt_fixed: None,
            end_time: 1.0,
            max_steps: None,
            domain: None,
            periodic: [None; 3],
            materials: Vec::new(),
            particles: Vec::new(),
            particle_walls: Vec::new(),
            repulsive_walls: Vec::new(),
            probes: Vec::new(),
            wall_motions: Vec::new(),
            seepage: crate::physics::seepage::SeepageSpec::default(),
            inflows: Vec::new(),
            outlets: Vec::new(),
            plugins: UserPlugins::default(),
        }
    }

    /// Add a plugin of your own: [`Scene::build`] calls its `build` after the particles are
    /// spawned and the built-in plugins are in place, so it can look materials up, add
    /// components to the particles, and add systems into the stage sets.
    pub fn add_plugin(&mut self, plugin: impl crate::ground::plugin::SphPlugin<V> + 'static) -> &mut Self {
        self.plugins.0.push(std::sync::Arc::new(plugin));
        self
    }

    /// Add a material; returns its index.
    pub fn add_material(&mut self, name: &str, spec: MaterialSpec) -> usize {
        self.materials.push((name.to_string(), spec));
        self.materials.len() - 1
    }

    /// Fill the box \[min, max\] with particles of `material` on the lattice
    /// min + (i + ½) dx, optionally hydrostatic below the box's top.
    pub fn add_box(&mut self, material: usize, min: V, max: V, velocity: V, hydrostatic: bool) {
        let mut counts = [1usize; 3];
        for a in 0..V::DIM {
            counts[a] = terrasph_scenario::lattice_count(max.get(a) - min.get(a), self.dx) as usize;
        }
        let up = up_axis(self.gravity);
        let surface = hydrostatic.then(|| self.box_top(min, max, up));
        let first = self.particles.len();
        for k in 0..counts[2] {
            for j in 0..counts[1] {
                for i in 0..counts[0] {
                    let mut x = min;
                    for (a, c) in [i, j, k].into_iter().enumerate().take(V::DIM) {
                        x.set(a, min.get(a) + (c as f64 + 0.5) * self.dx);
                    }
                    self.particles.push(ParticleSpec { material, x, v: velocity, surface, stress: None });
                }
            }
        }
        if hydrostatic && let MaterialSpec::Soil(soil) = &self.materials[material].1 {
            let (rho, k0) = (self.body_density(material), soil.k0);
            let g = self.gravity.length();
            for p in &mut self.particles[first..] {
                let depth = (surface.unwrap_or(0.0) - p.x.dot(up)).max(0.0);
                p.stress = Some(terrasph_core::constitutive::geostatic(rho * g * depth, k0));
                p.surface = None;
            }
        }
    }

    fn box_top(&self, min: V, max: V, up: V) -> f64 {
        // highest corner along "up"
        let mut top = f64::NEG_INFINITY;
        for corner in 0..(1 << V::DIM) {
            let mut c = min;
            for a in 0..V::DIM {
                if corner & (1 << a) != 0 {
                    c.set(a, max.get(a));
                }
            }
            top = top.max(c.dot(up));
        }
        top
    }

    /// Density the particles of material `m` carry \[kg/m³\]: the reference density, or for
    /// soil with a porosity n (seepage) the partial density (1 − n) ρ_s of its grain density.
    pub fn body_density(&self, m: usize) -> f64 {
        let rho = self.materials[m].1.density();
        match (&self.materials[m].1, self.seepage.soil.get(&m)) {
            (MaterialSpec::Soil(_), Some(s)) => s.partial_soil_density(rho),
            _ => rho,
        }
    }

    /// The smoothing length h \[m\].
    pub fn h(&self) -> f64 {
        self.h_over_dx * self.dx
    }

    /// The scene's plain data as the plugins' setup reads it (inflow, seepage).
    pub fn parts(&self) -> SceneParts<'_, V> {
        SceneParts {
            dx: self.dx,
            h: self.h(),
            gravity: self.gravity,
            materials: &self.materials,
            particles: &self.particles,
            particle_walls: &self.particle_walls,
            repulsive_walls: &self.repulsive_walls,
            wall_motions: &self.wall_motions,
            end_time: self.end_time,
        }
    }
}

pub use crate::ground::config::up_axis;
