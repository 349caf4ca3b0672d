//! The end-of-step work of the open boundaries: remove what reached an outlet, release what
//! left a nozzle, add new rows of jet and reservoir water.

use super::{InNozzle, Inflows};
use crate::ground::comm::Comm;
use crate::ground::components::*;
use crate::ground::config::{RunStatus, SimClock, SimConfig};
use crate::ground::materials::MaterialRegistry;
use crate::services::energy::{EnergyBudget, StoredEnergies, stored_energy, stored_models};
use crate::services::halo::{gather_by_id, owns_point};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// System (exclusive, `Integrate/Clock` after the watchdog, last evaluation of the step):
/// 1. outlets: every non-boundary particle inside an outlet box is despawned, in id order;
///    its kinetic, stored and potential energy (−m g·(x − x⁰), counted from its birth) go to
///    [`EnergyBudget::taken_out`] (its potential leaves [`EnergyBudget::potential`]);
/// 2. nozzles: buffer particles past the exit lose [`InNozzle`] (released); the emitter
///    advances by V Δt and new rows are spawned at the back of the buffer, each particle at
///    ρ₀, pressure 0, velocity V d, with the next ids; ½ m V² each goes to
///    [`EnergyBudget::brought_in`];
/// 3. reservoirs: a row at rest on top of the water when the surface is more than dx below the
///    level.
///
/// In a decomposed run each rank removes and releases the particles it owns, and the
/// counts and energies of every rank's are added in id order (the bits of one process);
/// every rank advances the emitters alike, spawns the new particles born in its slab (the
/// ids of one process) and reads a reservoir's surface as the highest over the ranks.
///
/// Reads the clock, the config, the materials and every particle component; writes
/// [`Inflows`], the budget, and spawns and despawns particles.
pub fn inflow_outflow_step<V: Vector>(world: &mut World) {
    if *world.resource::<RunStatus>() != RunStatus::Running {
        return;
    }
    let Some(mut inflows) = world.remove_resource::<Inflows<V>>() else { return };
    let (t, dt) = {
        let c = world.resource::<SimClock>();
        (c.time, c.dt)
    };
    let g = world.resource::<SimConfig<V>>().gravity;
    let registry = world.resource::<MaterialRegistry>().clone();
    let models = stored_models(&registry, world.get_resource::<StoredEnergies>());
    let mut budget = *world.resource::<EnergyBudget>();
    let comm = world.get_resource::<Comm>().cloned();
    // 1. Outlets.
    if !inflows.outlets.is_empty() {
        let mut q = world.query_filtered::<(
            Entity,
            &ParticleId,
            &MaterialId,
            &Position<V>,
            &InitialPosition<V>,
            &Velocity<V>,
            &Mass,
            &Density,
            &Pressure,
            &Stress,
        ), Without<Ghost>>();
        let mut gone: Vec<(u64, Entity, usize, f64, [f64; 3])> = q
            .iter(world)
            .filter(|r| !registry.get(*r.2).boundary)
            .filter_map(|(e, id, mat, x, x0, v, m, rho, p, s)| {
                let k = inflows.outlets.iter().position(|o| o.contains(x.0))?;
                let kinetic = 0.5 * m.0 * v.0.length_squared();
                let stored = stored_energy(&models[mat.0 as usize], m.0, rho.0, p.0, &s.0);
                let potential = -m.0 * g.dot(x.0 - x0.0);
                Some((id.0, e, k, m.0, [kinetic, stored, potential]))
            })
            .collect();
        gone.sort_unstable_by_key(|r| r.0);
        let mine =
            gone.iter().flat_map(|&(id, _, k, m, [a, b, c])| [f64::from_bits(id), k as f64, m, a, b, c]);
        for r in gather_by_id(comm.as_ref(), mine.collect(), 6).chunks_exact(6) {
            let (k, m, [kinetic, stored, potential]) = (r[1] as usize, r[2], [r[3], r[4], r[5]]);
            let energy = kinetic + stored + potential;
            inflows.outlets[k].removed.add(m, energy);
            budget.taken_out += energy;
            budget.kinetic -= kinetic;
            budget.elastic -= stored;
            budget.potential -= potential;
        }
        for (_, e, ..) in gone {
            world.despawn(e);
        }
    }
    // 2. Nozzles: release, then new rows.
    if !inflows.nozzles.is_empty() {
        let mut q =
            world.query_filtered::<(Entity, &ParticleId, &InNozzle, &Position<V>, &Mass), Without<Ghost>>();
        let mut out: Vec<(u64, Entity, u16, f64)> = q
            .iter(world)
            .filter(|(_, _, k, x, _)| inflows.nozzles.get(k.0 as usize).is_some_and(|n| n.past_exit(x.0)))
            .map(|(e, id, k, _, m)| (id.0, e, k.0, m.0))
            .collect();
        out.sort_unstable_by_key(|r| r.0);
        let mine = out.iter().flat_map(|&(id, _, k, m)| [f64::from_bits(id), k as f64, m]);
        for r in gather_by_id(comm.as_ref(), mine.collect(), 3).chunks_exact(3) {
            let (n, m) = (&mut inflows.nozzles[r[1] as usize], r[2]);
            n.released.add(m, 0.5 * m * n.speed * n.speed);
        }
        for (_, e, ..) in out {
            world.entity_mut(e).remove::<InNozzle>();
        }
        let mut births = Vec::new();
        for (k, n) in inflows.nozzles.iter_mut().enumerate() {
            let rows = n.advance(t, dt);
            let vel = n.velocity();
            let kinetic = 0.5 * n.mass * n.speed * n.speed;
            for offset in rows {
                for x in n.row(offset).collect::<Vec<_>>() {
                    let id = inflows.next_id;
                    inflows.next_id += 1;
                    if owns_point(world, x) {
                        births.push((
                            ParticleBundle::new(id, n.material, x, vel, n.mass, n.rho0),
                            InNozzle(k as u16),
                        ));
                    }
                    n.emitted.add(n.mass, kinetic);
                    budget.brought_in += kinetic;
                    budget.kinetic += kinetic;
                    budget.scale += kinetic + n.mass * g.length() * n.fall;
                }
            }
        }
        world.spawn_batch(births);
    }
    // 3. Reservoirs.
    if !inflows.reservoirs.is_empty() {
        let mut q = world.query::<(&MaterialId, &Position<V>)>();
        let water: Vec<bool> = registry.entries().iter().map(|m| m.phase == "water").collect();
        let mut tops: Vec<Option<f64>> = vec![None; inflows.reservoirs.len()];
        for (m, x) in q.iter(world) {
            if !water[m.0 as usize] {
                continue;
            }
            for (r, top) in inflows.reservoirs.iter().zip(tops.iter_mut()) {
                if r.watches(x.0) {
                    *top = Some(top.map_or(x.0.get(1), |tp: f64| tp.max(x.0.get(1))));
                }
            }
        }
        if let Some(comm) = &comm {
            // the highest over the ranks (each holds its own water and its ghosts)
            let mine: Vec<f64> = tops.iter().map(|t| t.unwrap_or(f64::NEG_INFINITY)).collect();
            for other in comm.gather_f64(&mine) {
                for (top, o) in tops.iter_mut().zip(other) {
                    if o.is_finite() {
                        *top = Some(top.map_or(o, |tp: f64| tp.max(o)));
                    }
                }
            }
        }
        let mut births = Vec::new();
        for (r, top) in inflows.reservoirs.iter_mut().zip(tops) {
            for x in r.refill(top) {
                let id = inflows.next_id;
                inflows.next_id += 1;
                if owns_point(world, x) {
                    births.push(ParticleBundle::new(id, r.material, x, V::ZERO, r.mass, r.rho0));
                }
                r.emitted.add(r.mass, 0.0);
                budget.scale += r.mass * g.length() * r.dx;
            }
        }
        world.spawn_batch(births);
    }
    world.insert_resource(budget);
    world.insert_resource(inflows);
}
