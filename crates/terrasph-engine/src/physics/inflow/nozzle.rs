//! A nozzle: a jet of water of a set width, speed and direction (module doc of
//! [`crate::inflow`] for the buffer treatment).
//!
//! Geometry (2D): the exit is the segment of length W across the direction d through
//! `position`; the buffer is the box behind it, depth L = ⌈2h/dx⌉ dx. A row holds
//! n = max(2, round(W/dx)) particles at the lateral offsets −W/2 + (k + ½) W/n, each of mass
//! m = ρ₀ dx W/n (so the row's volume is exactly dx W). A new row is born at the back of the
//! buffer each time the newest row has moved dx: the nozzle keeps the distance the newest row
//! has moved (`offset`, in \[0, dx)) and adds V Δt every step, so the emitted mass flux is
//! exactly ρ₀ V W per metre of thickness (to round-off), whatever the time step.
//!
//! In 3D the exit lies in the plane across d, spanned by e1 = d × a/|d × a| (a the coordinate
//! axis d has the smallest component along, the first of equal ones) and e2 = d × e1
//! ([`NozzleSection`]). A circular exit is the disc of diameter W: a row holds the points of
//! the square lattice of spacing W/n (the same n) along e1 and e2, centred on the exit, that
//! lie within W/2 of its centre, N of them, each of mass m = ρ₀ dx (π W²/4)/N, so the row's
//! volume is dx π W²/4 (to round-off) and the mass flux ρ₀ V π W²/4. A rectangular exit is
//! W along e1 by D along e2: a row holds n × n_D points, n_D = max(2, round(D/dx)), at
//! −W/2 + (k + ½) W/n along e1 and −D/2 + (l + ½) D/n_D along e2, each of mass
//! m = ρ₀ dx W D/(n n_D), so the row's volume is dx W D and the mass flux ρ₀ V W D.

use super::FlowCount;
use crate::ground::components::*;
use crate::ground::config::SimClock;
use crate::ground::config::StepStage;
use crate::ground::error::BuildError;
use crate::services::energy::EnergyBudget;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// A nozzle as a scene declares it (part of [`crate::Scene::inflows`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NozzleSpec<V: Vector> {
    /// Name (columns of `inflow_outflow.csv`).
    pub name: String,
    /// Index into `Scene::materials` (a water material).
    pub material: usize,
    /// Centre of the exit \[m\].
    pub position: V,
    /// Direction of the jet (normalised at build; must not be zero).
    pub direction: V,
    /// Width of the exit W \[m\].
    pub width: f64,
    /// Shape of the exit in 3D; a 2D nozzle takes [`NozzleSection::Circle`] (its exit is the
    /// segment of length W).
    pub section: NozzleSection,
    /// Jet speed V \[m/s\].
    pub speed: f64,
    /// Start time \[s\].
    pub start: f64,
    /// Stop time \[s\]; None: never.
    pub stop: Option<f64>,
}

/// The cross-section of a 3D nozzle's exit, across d (module doc: e1, e2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum NozzleSection {
    /// The disc of diameter W (in 2D: the segment of length W).
    #[default]
    Circle,
    /// The rectangle W along e1 by `depth` along e2 (3D only).
    Rectangle {
        /// Side D along e2 \[m\].
        depth: f64,
    },
}

/// Marker: the particle is in the buffer of nozzle `.0` (moved at the jet's velocity).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct InNozzle(pub u16);

/// A nozzle at run time: its geometry and what it has emitted.
#[derive(Clone, Debug, PartialEq)]
pub struct Nozzle<V: Vector> {
    /// Name.
    pub name: String,
    /// Material of the jet.
    pub material: MaterialId,
    /// Centre of the exit \[m\].
    pub position: V,
    /// Unit direction d.
    pub direction: V,
    /// Unit vector across the exit (in 3D e1, the first of the two across the exit, along
    /// which W is measured).
    pub lateral: V,
    /// The offsets of a row's particles from the row's centre \[m\]: along `lateral` in 2D, in
    /// the exit across d in 3D.
    pub offsets: Vec<V>,
    /// Width W \[m\].
    pub width: f64,
    /// Shape of the exit (3D).
    pub section: NozzleSection,
    /// Speed V \[m/s\].
    pub speed: f64,
    /// Start time \[s\].
    pub start: f64,
    /// Stop time \[s\].
    pub stop: Option<f64>,
    /// Row spacing dx \[m\].
    pub dx: f64,
    /// Buffer depth L \[m\].
    pub depth: f64,
    /// Particles in a row.
    pub across: usize,
    /// Mass of one particle m = ρ₀ dx W/n \[kg/m\] (2D), ρ₀ dx (π W²/4)/N \[kg\] (3D, a
    /// circle), ρ₀ dx W D/(n n_D) \[kg\] (3D, a rectangle).
    pub mass: f64,
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Height of the exit above the lowest particle of the scene \[m\] (for the energy scale).
    pub fall: f64,
    /// Distance the newest row has moved since its birth \[m\], in \[0, dx).
    pub offset: f64,
    /// Whether the jet has started (the buffer was filled).
    pub active: bool,
    /// Particles born so far.
    pub emitted: FlowCount,
    /// Particles that have crossed the exit so far (the jet's own flux).
    pub released: FlowCount,
    /// Work of the nozzle on its buffer particles so far \[J/m\].
    pub work: f64,
}

impl<V: Vector> Nozzle<V> {
    /// The run-time nozzle of `spec` at spacing `dx`, smoothing length `h`, reference density
    /// `rho0`, material `material`; `fall` is the exit's height above the lowest particle.
    /// Errors: a zero direction; a rectangular section in 2D.
    pub fn new(
        spec: &NozzleSpec<V>,
        material: MaterialId,
        dx: f64,
        h: f64,
        rho0: f64,
        fall: f64,
    ) -> Result<Self, BuildError> {
        let len = spec.direction.length();
        if !(len > 0.0 && len.is_finite()) {
            return Err(BuildError::NozzleDirection(spec.name.clone()));
        }
        if V::DIM == 2 && spec.section != NozzleSection::Circle {
            return Err(BuildError::NozzleSection(spec.name.clone()));
        }
        let d = spec.direction / len;
        let n = ((spec.width / dx).round() as usize).max(2);
        let spacing = spec.width / n as f64;
        let at = |k: usize| -0.5 * spec.width + (k as f64 + 0.5) * spacing;
        let (lateral, offsets, mass) = if V::DIM == 2 {
            let mut lateral = V::ZERO;
            lateral.set(0, -d.get(1));
            lateral.set(1, d.get(0));
            // ρ₀ × (dx × W/n): a row's volume is exactly dx W (2D, per metre of thickness)
            (lateral, (0..n).map(|k| lateral * at(k)).collect::<Vec<V>>(), rho0 * dx * spec.width / n as f64)
        } else {
            // two unit vectors across d: e1 ⟂ d and the axis d is least along, e2 = d × e1
            let d3 = d.to3();
            let axis = (0..3).min_by(|&a, &b| d3[a].abs().total_cmp(&d3[b].abs())).unwrap_or(0);
            let e1 = d3.cross(glam::DVec3::AXES[axis]).normalize();
            let e2 = d3.cross(e1);
            let (offsets, mass) = match spec.section {
                NozzleSection::Circle => {
                    let r2 = 0.25 * spec.width * spec.width * (1.0 + 1e-12);
                    let offsets: Vec<V> = (0..n * n)
                        .map(|k| e1 * at(k % n) + e2 * at(k / n))
                        .filter(|o| o.length_squared() <= r2)
                        .map(V::from3)
                        .collect();
                    // ρ₀ × dx (π W²/4)/N: a row's volume is dx π W²/4 \[m³\]
                    let area = std::f64::consts::PI * 0.25 * spec.width * spec.width;
                    let mass = rho0 * dx * area / offsets.len() as f64;
                    (offsets, mass)
                }
                NozzleSection::Rectangle { depth } => {
                    let nd = ((depth / dx).round() as usize).max(2);
                    let along = |l: usize| -0.5 * depth + (l as f64 + 0.5) * depth / nd as f64;
                    let offsets: Vec<V> =
                        (0..n * nd).map(|k| V::from3(e1 * at(k % n) + e2 * along(k / n))).collect();
                    // ρ₀ × dx W D/(n n_D): a row's volume is dx W D \[m³\]
                    (offsets, rho0 * dx * spec.width * depth / (n * nd) as f64)
                }
            };
            (V::from3(e1), offsets, mass)
        };
        let across = offsets.len();
        let rows = terrasph_scenario::nozzle_buffer_rows(h / dx);
        Ok(Nozzle {
            name: spec.name.clone(),
            material,
            position: spec.position,
            direction: d,
            lateral,
            offsets,
            width: spec.width,
            section: spec.section,
            speed: spec.speed,
            start: spec.start,
            stop: spec.stop,
            dx,
            depth: rows as f64 * dx,
            across,
            mass,
            rho0,
            fall,
            offset: 0.0,
            active: false,
            emitted: FlowCount::default(),
            released: FlowCount::default(),
            work: 0.0,
        })
    }

    /// The jet's velocity V d \[m/s\].
    pub fn velocity(&self) -> V {
        self.direction * self.speed
    }

    /// Rows in the buffer.
    pub fn rows(&self) -> usize {
        (self.depth / self.dx).round() as usize
    }

    /// The points of a row `offset` ahead of the back of the buffer \[m\], across the exit.
    pub fn row(&self, offset: f64) -> impl Iterator<Item = V> + '_ {
        let back = self.position - self.direction * self.depth;
        self.offsets.iter().map(move |&o| back + self.direction * offset + o)
    }

    /// Every point the nozzle's buffer can hold (for the default domain) \[m\].
    pub fn extent(&self) -> Vec<V> {
        let mut pts: Vec<V> = self.row(0.0).collect();
        pts.extend(self.row(self.depth));
        pts
    }

    /// Whether a particle at `x` has crossed the exit plane.
    pub fn past_exit(&self, x: V) -> bool {
        (x - self.position).dot(self.direction) >= 0.0
    }

    /// Advance the emitter over the step (t_end − dt, t_end\]; returns the offsets of the rows
    /// to add, oldest first. The first step that ends at or after `start` fills the buffer
    /// (rows at 0, dx, …, L − dx, the front row first).
    pub fn advance(&mut self, t_end: f64, dt: f64) -> Vec<f64> {
        let stopped = |t: f64| self.stop.is_some_and(|s| t >= s);
        if !self.active {
            if t_end >= self.start && !stopped(t_end) {
                self.active = true;
                self.offset = 0.0;
                return (0..self.rows()).rev().map(|k| k as f64 * self.dx).collect();
            }
            return Vec::new();
        }
        let t0 = (t_end - dt).max(self.start);
        let t1 = self.stop.map_or(t_end, |s| s.min(t_end));
        if t1 <= t0 {
            return Vec::new();
        }
        self.offset += self.speed * (t1 - t0);
        let mut rows = Vec::new();
        while self.offset >= self.dx {
            self.offset -= self.dx;
            rows.push(self.offset);
        }
        rows
    }
}

/// System (`Integrate/Update`, before the integrator): particles in a nozzle's buffer move at
/// the jet's velocity: their acceleration and density rate are set to zero and their velocity
/// to V d (Tafuni et al. 2018, §3: buffer particles have prescribed velocity). In the last
/// evaluation of the step, the work of the force that does this, −m aⁿ·V Δt per particle, is
/// added to the nozzle's `work` and to [`EnergyBudget::brought_in`] (summed in id order; in a
/// decomposed run each rank drives the buffer particles it owns, and the work of every
/// rank's is added in id order).
/// Reads InNozzle, ParticleId, Mass, the clock, the stage, [`super::Inflows`]; writes
/// Acceleration, DensityRate, Velocity, HalfVelocity, the nozzles' work, the budget.
#[allow(clippy::type_complexity)]
pub fn drive_nozzle_buffer<V: Vector>(
    clock: Res<SimClock>,
    stage: Option<Res<StepStage>>,
    mut inflows: ResMut<super::Inflows<V>>,
    mut budget: ResMut<EnergyBudget>,
    mut query: Query<
        (
            &InNozzle,
            &ParticleId,
            &Mass,
            &mut Acceleration<V>,
            &mut DensityRate,
            &mut Velocity<V>,
            &mut HalfVelocity<V>,
        ),
        Without<crate::ground::components::Ghost>,
    >,
    comm: Option<Res<crate::ground::comm::Comm>>,
) {
    let last = stage.is_none_or(|s| s.is_last());
    let mut work: Vec<(u64, u16, f64)> = Vec::new();
    for (k, id, m, mut a, mut drho, mut v, mut vh) in query.iter_mut() {
        let Some(n) = inflows.nozzles.get(k.0 as usize) else { continue };
        let vel = n.velocity();
        if last {
            work.push((id.0, k.0, -m.0 * a.0.dot(vel) * clock.dt));
        }
        a.0 = V::ZERO;
        drho.0 = 0.0;
        v.0 = vel;
        vh.0 = vel;
    }
    if !last {
        return;
    }
    work.sort_unstable_by_key(|w| w.0);
    let mine = work.iter().flat_map(|&(id, k, w)| [f64::from_bits(id), k as f64, w]).collect();
    for r in crate::services::halo::gather_by_id(comm.as_deref(), mine, 3).chunks_exact(3) {
        inflows.nozzles[r[1] as usize].work += r[2];
        budget.brought_in += r[2];
    }
}
