//! Round trips and refusals of the checkpoint layout.

use super::*;
use glam::DVec2;

/// A checkpoint with every optional part present: two particles, an inflow state, a
/// plugin field and a skin reference.
fn sample() -> Checkpoint<DVec2> {
    let particle = |id: u64| ParticleRecord {
        id,
        material: 1,
        x: DVec2::new(0.1 * id as f64, 0.2),
        x0: DVec2::new(0.0, 0.2),
        v: DVec2::new(1.0, -2.0),
        vh: DVec2::new(0.5, -1.5),
        a: DVec2::new(0.0, -9.81),
        mass: 1.25,
        rho: 1000.5,
        rho_half: 1000.25,
        drho: -3.0,
        p: 101.0,
        stress: SymTensor { xx: 1.0, yy: 2.0, zz: 3.0, xy: 4.0, yz: 5.0, xz: 6.0 },
        plastic: (id == 1).then_some(0.01),
    };
    let count = FlowCount { particles: 3, mass: 2.5, energy: 0.125 };
    Checkpoint {
        scene_tag: 0xdead_beef,
        clock: CheckpointClock {
            time: 0.5,
            step: 42,
            dt: 1e-4,
            dt_prev: 9e-5,
            dt_min: Some((8e-5, StepLimit::Force)),
            dt_largest: Some((1.2e-4, StepLimit::Cfl)),
            last_limit: Some(StepLimit::Drag),
        },
        next_frame: 0.6,
        next_probe: 0.55,
        frames_written: 6,
        probe_rows: 11,
        energy_rows: 12,
        energy_last: 0.45,
        last_probe_row: vec![0.5, 1.0, -2.0],
        energy: EnergyBudget { initial: 10.0, kinetic: 1.0, scale: 10.0, ..EnergyBudget::default() },
        watchdog: WatchdogState { dt_first: Some(1e-4) },
        checkpoint_every: Some(0.1),
        inflow: Some(InflowCheckpoint {
            next_id: 7,
            nozzles: vec![(0.003, true, count, count, 0.75)],
            reservoirs: vec![count],
            outlets: vec![count, FlowCount::default()],
            buffer: vec![(5, 0), (6, 0)],
            series_rows: 4,
            series_next: 0.7,
        }),
        pore_coupling: Some(PoreCouplingStats {
            limited_steps: 3,
            limited_particle_steps: 17,
            smallest_factor: 0.25,
            largest_omega_dt: 1.5,
        }),
        compaction: Some(CompactionStats { acted_steps: 2, acted_particle_steps: 5, densest: 1.07 }),
        plugin_fields: vec![("heat.temperature".into(), vec![293.0, f64::NAN])],
        particles: vec![particle(1), particle(2)],
        neighbour_reference: Some(vec![DVec2::new(0.1, 0.2), DVec2::new(0.2, 0.2)]),
    }
}

/// Whether `a` and `b` hold the same values (plugin values compared by their bits: NaN
/// marks a particle without one).
fn same(a: &Checkpoint<DVec2>, b: &Checkpoint<DVec2>) -> bool {
    let strip = |c: &Checkpoint<DVec2>| Checkpoint { plugin_fields: Vec::new(), ..c.clone() };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    strip(a) == strip(b)
        && a.plugin_fields.len() == b.plugin_fields.len()
        && a.plugin_fields.iter().zip(&b.plugin_fields).all(|(x, y)| x.0 == y.0 && bits(&x.1) == bits(&y.1))
}

#[test]
fn round_trip_keeps_every_value() {
    let c = sample();
    let bytes = c.to_bytes();
    let back = Checkpoint::<DVec2>::from_bytes(&bytes).unwrap();
    assert!(same(&c, &back), "{back:?}");
    assert_eq!(back.to_bytes(), bytes);
    let bare = Checkpoint {
        inflow: None,
        pore_coupling: None,
        compaction: None,
        neighbour_reference: None,
        plugin_fields: Vec::new(),
        ..c
    };
    assert_eq!(Checkpoint::<DVec2>::from_bytes(&bare.to_bytes()).unwrap(), bare);
}

/// Rewrites the checksum after a change to the bytes before it.
fn reseal(bytes: &mut [u8]) {
    let end = bytes.len() - 8;
    let sum = fnv1a(&bytes[..end]);
    bytes[end..].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn bad_magic_is_refused() {
    let mut bytes = sample().to_bytes();
    bytes[0] = b'X';
    let e = Checkpoint::<DVec2>::from_bytes(&bytes).unwrap_err();
    assert_eq!(e, FormatError::BadMagic);
    assert_eq!(e.to_string(), "not a terrasph checkpoint (bad magic bytes)");
}

#[test]
fn another_version_is_refused() {
    let mut bytes = sample().to_bytes();
    bytes[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    reseal(&mut bytes);
    let e = Checkpoint::<DVec2>::from_bytes(&bytes).unwrap_err();
    assert_eq!(e, FormatError::Version { found: FORMAT_VERSION + 1 });
    assert_eq!(
        e.to_string(),
        format!("format version {}; this terrasph reads version {FORMAT_VERSION}", FORMAT_VERSION + 1)
    );
}

#[test]
fn another_dimension_is_refused() {
    let bytes = sample().to_bytes();
    let e = Checkpoint::<glam::DVec3>::from_bytes(&bytes).unwrap_err();
    assert_eq!(e.to_string(), "it is a 2D checkpoint; the scene is 3D");
}

#[test]
fn a_flipped_bit_fails_the_checksum() {
    let mut bytes = sample().to_bytes();
    let k = HEADER + 20;
    bytes[k] ^= 1;
    assert_eq!(Checkpoint::<DVec2>::from_bytes(&bytes).unwrap_err(), FormatError::Checksum);
}

#[test]
fn truncation_anywhere_is_refused() {
    let bytes = sample().to_bytes();
    for n in 0..bytes.len() {
        let e = Checkpoint::<DVec2>::from_bytes(&bytes[..n]).unwrap_err();
        if n < HEADER + 8 {
            assert_eq!(e, FormatError::TooShort { len: n });
        } else {
            let announced = Some(bytes.len() as u64);
            assert_eq!(e, FormatError::Length { len: n, announced }, "{n} bytes");
        }
    }
    let e = Checkpoint::<DVec2>::from_bytes(&bytes[..10]).unwrap_err();
    assert_eq!(e.to_string(), "the file is truncated (10 bytes, the header alone is 32)");
}

#[test]
fn a_payload_that_ends_early_is_refused() {
    // A consistent header and checksum around a payload cut short: the reader says where.
    let bytes = sample().to_bytes();
    let cut = 20;
    let mut short = bytes[..HEADER].to_vec();
    short[24..32].copy_from_slice(&(cut as u64).to_le_bytes());
    short.extend_from_slice(&bytes[HEADER..HEADER + cut]);
    short.extend_from_slice(&[0; 8]);
    reseal(&mut short);
    let e = Checkpoint::<DVec2>::from_bytes(&short).unwrap_err();
    assert_eq!(e, FormatError::EndsEarly { at: 16, len: cut });
}
