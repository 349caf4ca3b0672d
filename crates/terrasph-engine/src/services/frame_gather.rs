//! A frame of a decomposed run (`services::halo`): every rank's own particles, gathered on
//! rank 0 and merged by particle id, so that it is the frame one process writes (the
//! same rows in the same order; `build_frame` sorts by id).

use crate::ground::comm::Comm;
use terrasph_io::{Field, FieldData, Frame};

/// Words (8 bytes) per particle of a field.
fn width(d: &FieldData) -> usize {
    match d {
        FieldData::Scalar(_) | FieldData::Int(_) => 1,
        FieldData::Vector(_) => 3,
        FieldData::SymTensor(_) => 6,
    }
}

/// Rank 0 gets the frame of every rank's particles (`frame` is this rank's, every rank's
/// with the same fields); the other ranks get `None`. Collective.
pub fn gather_frame(comm: &Comm, frame: &Frame) -> Option<Frame> {
    let words = 5 + frame.fields.iter().map(|f| width(&f.data)).sum::<usize>();
    let mut bytes: Vec<u8> = Vec::with_capacity(frame.len() * words * 8);
    let mut put = |w: u64| bytes.extend_from_slice(&w.to_le_bytes());
    for i in 0..frame.len() {
        put(frame.ids[i]);
        put(frame.phase[i] as u64);
        frame.positions[i].iter().for_each(|x| put(x.to_bits()));
        for f in &frame.fields {
            match &f.data {
                FieldData::Scalar(v) => put(v[i].to_bits()),
                FieldData::Int(v) => put(v[i] as u64),
                FieldData::Vector(v) => v[i].iter().for_each(|x| put(x.to_bits())),
                FieldData::SymTensor(v) => v[i].iter().for_each(|x| put(x.to_bits())),
            }
        }
    }
    let mut sends = vec![Vec::new(); comm.size()];
    sends[0] = bytes;
    let got = comm.0.exchange(sends);
    if comm.rank() != 0 {
        return None;
    }
    let rows: Vec<Vec<u64>> = got
        .iter()
        .flat_map(|b| {
            let w: Vec<u64> =
                b.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
            w.chunks_exact(words).map(<[u64]>::to_vec).collect::<Vec<_>>()
        })
        .collect();
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_unstable_by_key(|&k| rows[k][0]);
    let f = |w: u64| f64::from_bits(w);
    let three = |r: &[u64], k: usize| [f(r[k]), f(r[k + 1]), f(r[k + 2])];
    let mut fields = Vec::with_capacity(frame.fields.len());
    let mut at = 5;
    for field in &frame.fields {
        let k = at;
        let col = |g: &dyn Fn(&[u64]) -> f64| order.iter().map(|&i| g(&rows[i])).collect::<Vec<f64>>();
        let data = match &field.data {
            FieldData::Scalar(_) => FieldData::Scalar(col(&|r| f(r[k]))),
            FieldData::Int(_) => FieldData::Int(order.iter().map(|&i| rows[i][k] as i64).collect()),
            FieldData::Vector(_) => FieldData::Vector(order.iter().map(|&i| three(&rows[i], k)).collect()),
            FieldData::SymTensor(_) => FieldData::SymTensor(
                order.iter().map(|&i| std::array::from_fn(|c| f(rows[i][k + c]))).collect(),
            ),
        };
        at += width(&field.data);
        fields.push(Field::new(field.name.clone(), field.unit.clone(), data));
    }
    Some(Frame {
        index: frame.index,
        step: frame.step,
        time: frame.time,
        dim: frame.dim,
        ids: order.iter().map(|&i| rows[i][0]).collect(),
        phase: order.iter().map(|&i| rows[i][1] as u16).collect(),
        phase_names: frame.phase_names.clone(),
        positions: order.iter().map(|&i| three(&rows[i], 2)).collect(),
        fields,
    })
}
