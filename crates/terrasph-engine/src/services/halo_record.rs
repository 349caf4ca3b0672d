//! The record a decomposed run sends for one particle (`services::halo`): its whole state,
//! the engine's components and the plugins' registered values ([`HaloFields`]), as f64 words,
//! and the spawning or refreshing of particles from records. A ghost and a migrant are made
//! of the same record, so a particle handed on carries exactly what its owner held.

use crate::ground::components::*;
use bevy_ecs::prelude::*;
use terrasph_core::{SymTensor, Vector};

/// The per-particle values plugins keep in their own components (the soil's plastic strain),
/// carried in each record beside the engine's components: registered once per plugin in its
/// `build` ([`add_halo_field`]), read from the owner and written into the ghost or migrant
/// (NaN, skipped, where a particle has none). The same shape as a checkpoint field.
#[derive(Resource, Clone, Debug, Default)]
pub struct HaloFields(pub Vec<crate::services::checkpoint_fields::CheckpointField>);

/// Register `field` to be carried to ghosts and migrants (a second registration under the
/// same name replaces the first).
pub fn add_halo_field(world: &mut World, field: crate::services::checkpoint_fields::CheckpointField) {
    let mut fields = world.get_resource_or_insert_with(HaloFields::default);
    match fields.0.iter_mut().find(|f| f.name == field.name) {
        Some(f) => *f = field,
        None => fields.0.push(field),
    }
}

/// Words (f64) of one particle's record with `extra` plugin values.
fn record_words<V: Vector>(extra: usize) -> usize {
    2 + 5 * V::DIM + 5 + 6 + extra
}

/// The registered plugin values, in registration order.
pub(crate) fn halo_fields(world: &World) -> Vec<crate::services::checkpoint_fields::CheckpointField> {
    world.get_resource::<HaloFields>().map(|f| f.0.clone()).unwrap_or_default()
}

/// The components a record carries.
type StateQuery<V> = (
    &'static ParticleId,
    &'static MaterialId,
    &'static Position<V>,
    &'static InitialPosition<V>,
    &'static Velocity<V>,
    &'static HalfVelocity<V>,
    &'static Acceleration<V>,
    &'static Mass,
    &'static Density,
    &'static HalfDensity,
    &'static DensityRate,
    &'static Pressure,
    &'static Stress,
);

fn push_vec<V: Vector>(out: &mut Vec<u8>, v: V) {
    for a in 0..V::DIM {
        out.extend_from_slice(&v.get(a).to_le_bytes());
    }
}

/// Appends the whole state of each of `entities` to `out` ([`record_words`] words each).
pub(crate) fn encode<V: Vector>(world: &mut World, entities: &[Entity], out: &mut Vec<u8>) {
    let fields = halo_fields(world);
    let mut q = world.query::<StateQuery<V>>();
    out.reserve(entities.len() * record_words::<V>(fields.len()) * 8);
    for &e in entities {
        let (id, m, x, x0, v, vh, a, mass, rho, rhoh, drho, p, s) =
            q.get(world, e).expect("a particle the halo holds has every state component");
        out.extend_from_slice(&id.0.to_le_bytes());
        out.extend_from_slice(&(m.0 as u64).to_le_bytes());
        for w in [x.0, x0.0, v.0, vh.0, a.0] {
            push_vec(out, w);
        }
        for w in [mass.0, rho.0, rhoh.0, drho.0, p.0, s.0.xx, s.0.yy, s.0.zz, s.0.xy, s.0.yz, s.0.xz] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        for f in &fields {
            out.extend_from_slice(&(f.read)(world, e).unwrap_or(f64::NAN).to_le_bytes());
        }
    }
}

/// One decoded record.
pub(crate) struct Record<V: Vector> {
    id: u64,
    material: u16,
    vectors: [V; 5],
    scalars: [f64; 5],
    stress: SymTensor,
}

/// Decoded records and, `extra` per record in record order, the plugins' values
/// ([`HaloFields`], NaN where a particle has none): one flat column, so a refresh allocates
/// nothing per particle.
pub(crate) struct Records<V: Vector> {
    pub(crate) records: Vec<Record<V>>,
    extra: Vec<f64>,
}

pub(crate) fn decode<V: Vector>(bytes: &[u8], extra: usize) -> Records<V> {
    let words: Vec<u64> =
        bytes.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
    let per = record_words::<V>(extra);
    let s0 = 2 + 5 * V::DIM;
    let values =
        words.chunks_exact(per).flat_map(|w| w[s0 + 11..].iter().map(|&b| f64::from_bits(b))).collect();
    Records { records: decode_states(&words, per), extra: values }
}

fn decode_states<V: Vector>(words: &[u64], per: usize) -> Vec<Record<V>> {
    words
        .chunks_exact(per)
        .map(|w| {
            let f = |k: usize| f64::from_bits(w[k]);
            let vec_at = |k: usize| {
                let mut v = V::ZERO;
                for a in 0..V::DIM {
                    v.set(a, f(k + a));
                }
                v
            };
            let d = V::DIM;
            let s0 = 2 + 5 * d;
            Record {
                id: w[0],
                material: w[1] as u16,
                vectors: [vec_at(2), vec_at(2 + d), vec_at(2 + 2 * d), vec_at(2 + 3 * d), vec_at(2 + 4 * d)],
                scalars: [f(s0), f(s0 + 1), f(s0 + 2), f(s0 + 3), f(s0 + 4)],
                stress: SymTensor {
                    xx: f(s0 + 5),
                    yy: f(s0 + 6),
                    zz: f(s0 + 7),
                    xy: f(s0 + 8),
                    yz: f(s0 + 9),
                    xz: f(s0 + 10),
                },
            }
        })
        .collect()
}

/// The components a refresh writes.
type StateQueryMut<V> = (
    &'static mut ParticleId,
    &'static mut MaterialId,
    &'static mut Position<V>,
    &'static mut InitialPosition<V>,
    &'static mut Velocity<V>,
    &'static mut HalfVelocity<V>,
    &'static mut Acceleration<V>,
    &'static mut Mass,
    &'static mut Density,
    &'static mut HalfDensity,
    &'static mut DensityRate,
    &'static mut Pressure,
    &'static mut Stress,
);

/// Writes each record into the components of its entity (`entities[k]` gets `records[k]`).
pub(crate) fn apply<V: Vector>(world: &mut World, entities: &[Entity], decoded: &Records<V>) {
    let mut q = world.query::<StateQueryMut<V>>();
    for (&e, r) in entities.iter().zip(&decoded.records) {
        let (
            mut id,
            mut m,
            mut x,
            mut x0,
            mut v,
            mut vh,
            mut a,
            mut mass,
            mut rho,
            mut rhoh,
            mut drho,
            mut p,
            mut s,
        ) = q.get_mut(world, e).expect("a particle the halo holds has every state component");
        id.0 = r.id;
        m.0 = r.material;
        x.0 = r.vectors[0];
        x0.0 = r.vectors[1];
        v.0 = r.vectors[2];
        vh.0 = r.vectors[3];
        a.0 = r.vectors[4];
        mass.0 = r.scalars[0];
        rho.0 = r.scalars[1];
        rhoh.0 = r.scalars[2];
        drho.0 = r.scalars[3];
        p.0 = r.scalars[4];
        s.0 = r.stress;
    }
    let fields = halo_fields(world);
    if fields.is_empty() {
        return;
    }
    for (&e, values) in entities.iter().zip(decoded.extra.chunks_exact(fields.len())) {
        for (f, &v) in fields.iter().zip(values) {
            if !v.is_nan() {
                (f.write)(world, e, v);
            }
        }
    }
}

/// Spawns one particle per record (a ghost when `ghost`), in record order.
pub(crate) fn spawn<V: Vector>(world: &mut World, decoded: &Records<V>, ghost: bool) -> Vec<Entity> {
    let entities: Vec<Entity> = decoded
        .records
        .iter()
        .map(|r| {
            let b = ParticleBundle::new(
                r.id,
                MaterialId(r.material),
                r.vectors[0],
                r.vectors[2],
                r.scalars[0],
                r.scalars[1],
            );
            if ghost { world.spawn((b, Ghost)).id() } else { world.spawn(b).id() }
        })
        .collect();
    apply(world, &entities, decoded);
    entities
}

/// Keeps only `keep` of the world's particles, respawned in particle-id order (the build's
/// order, in which neighbours sit near each other in storage) with their whole state and
/// the plugins' halo fields: despawning the others one by one would fill the holes with
/// particles from the far end of the table (`Simulation::decompose`).
pub fn keep_in_id_order<V: Vector>(world: &mut World, keep: &[Entity]) {
    let mut ids: Vec<(u64, Entity)> =
        keep.iter().map(|&e| (world.get::<ParticleId>(e).map_or(0, |i| i.0), e)).collect();
    ids.sort_unstable_by_key(|p| p.0);
    let order: Vec<Entity> = ids.into_iter().map(|p| p.1).collect();
    let mut bytes = Vec::new();
    encode::<V>(world, &order, &mut bytes);
    let all: Vec<Entity> = world.query_filtered::<Entity, With<ParticleId>>().iter(world).collect();
    for e in all {
        world.despawn(e);
    }
    let extra = halo_fields(world).len();
    spawn(world, &decode::<V>(&bytes, extra), false);
}
