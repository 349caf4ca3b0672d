//! VTK XML UnstructuredGrid (`.vtu`) with appended raw binary data.
//!
//! Layout: one `VTK_VERTEX` cell per particle; PointData arrays `id`
//! (Int64), `phase` (Int32), then every field in order (Scalar: Float64 x1,
//! Vector: Float64 x3, SymTensor: Float64 x6 in order xx,yy,zz,xy,yz,xz,
//! Int: Int64 x1). Data blocks are little-endian, each preceded by a UInt64
//! byte count (`header_type="UInt64"`).

use std::fmt::Write as _;
use std::fs;
use std::io::{self, Write};
use std::path::Path;

use crate::atomic::atomic_write_with;
use crate::csv_frame::Num;
use crate::{FieldData, Frame, OutputError};

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// One appended data block.
enum Payload<'a> {
    Points(&'a [[f64; 3]]),
    F64(&'a [f64]),
    F64x3(&'a [[f64; 3]]),
    F64x6(&'a [[f64; 6]]),
    I64(&'a [i64]),
    IdsAsI64(&'a [u64]),
    PhaseAsI32(&'a [u16]),
    /// connectivity 0..n
    Connectivity(usize),
    /// offsets 1..=n
    Offsets(usize),
    /// n times VTK_VERTEX
    Types(usize),
}

impl Payload<'_> {
    fn vtk_type(&self) -> &'static str {
        match self {
            Payload::Points(_) | Payload::F64(_) | Payload::F64x3(_) | Payload::F64x6(_) => "Float64",
            Payload::I64(_) | Payload::IdsAsI64(_) | Payload::Connectivity(_) | Payload::Offsets(_) => {
                "Int64"
            }
            Payload::PhaseAsI32(_) => "Int32",
            Payload::Types(_) => "UInt8",
        }
    }

    fn components(&self) -> usize {
        match self {
            Payload::Points(_) | Payload::F64x3(_) => 3,
            Payload::F64x6(_) => 6,
            _ => 1,
        }
    }

    /// Size of the data in bytes (without the UInt64 header).
    fn byte_len(&self) -> usize {
        match self {
            Payload::Points(v) | Payload::F64x3(v) => v.len() * 24,
            Payload::F64x6(v) => v.len() * 48,
            Payload::F64(v) => v.len() * 8,
            Payload::I64(v) => v.len() * 8,
            Payload::IdsAsI64(v) => v.len() * 8,
            Payload::PhaseAsI32(v) => v.len() * 4,
            Payload::Connectivity(n) | Payload::Offsets(n) => n * 8,
            Payload::Types(n) => *n,
        }
    }

    fn write(&self, w: &mut impl Write) -> io::Result<()> {
        w.write_all(&(self.byte_len() as u64).to_le_bytes())?;
        match self {
            Payload::Points(v) | Payload::F64x3(v) => {
                for x in v.iter().flatten() {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            Payload::F64x6(v) => {
                for x in v.iter().flatten() {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            Payload::F64(v) => {
                for x in *v {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            Payload::I64(v) => {
                for x in *v {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            Payload::IdsAsI64(v) => {
                for &x in *v {
                    w.write_all(&(x as i64).to_le_bytes())?;
                }
            }
            Payload::PhaseAsI32(v) => {
                for &x in *v {
                    w.write_all(&i32::from(x).to_le_bytes())?;
                }
            }
            Payload::Connectivity(n) => {
                for i in 0..*n as i64 {
                    w.write_all(&i.to_le_bytes())?;
                }
            }
            Payload::Offsets(n) => {
                for i in 1..=*n as i64 {
                    w.write_all(&i.to_le_bytes())?;
                }
            }
            Payload::Types(n) => {
                for _ in 0..*n {
                    w.write_all(&[VTK_VERTEX])?;
                }
            }
        }
        Ok(())
    }
}

/// Escapes text for use inside an XML attribute value.
pub(crate) fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Makes text safe inside an XML comment (no `--`).
fn xml_comment(s: &str) -> String {
    let mut s = s.to_string();
    while s.contains("--") {
        s = s.replace("--", "- -");
    }
    if s.ends_with('-') {
        s.push(' ');
    }
    s
}

/// Appends the data set's `FieldData` with its time \[s\] (`TimeValue`, which ParaView reads).
pub(crate) fn push_time_value(xml: &mut String, time: f64) {
    xml.push_str("    <FieldData>\n");
    let _ = writeln!(
        xml,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>"
    );
    xml.push_str("    </FieldData>\n");
}

/// The data blocks of `frame`'s VTU file, in file order: (section, name, payload), section
/// 0 = Points, 1 = Cells, 2 = PointData.
fn blocks(frame: &Frame) -> Vec<(u8, &str, Payload<'_>)> {
    let n = frame.len();
    let mut blocks: Vec<(u8, &str, Payload)> = vec![
        (0, "Points", Payload::Points(&frame.positions)),
        (1, "connectivity", Payload::Connectivity(n)),
        (1, "offsets", Payload::Offsets(n)),
        (1, "types", Payload::Types(n)),
        (2, "id", Payload::IdsAsI64(&frame.ids)),
        (2, "phase", Payload::PhaseAsI32(&frame.phase)),
    ];
    for f in &frame.fields {
        let p = match &f.data {
            FieldData::Scalar(v) => Payload::F64(v),
            FieldData::Vector(v) => Payload::F64x3(v),
            FieldData::Int(v) => Payload::I64(v),
            FieldData::SymTensor(v) => Payload::F64x6(v),
        };
        blocks.push((2, &f.name, p));
    }
    blocks
}

/// `(name, VTK type, components)` of the point arrays [`write_vtu`] writes for `frame`, in
/// file order (a `.pvtu` over such files lists the same).
pub(crate) fn point_arrays(frame: &Frame) -> Vec<(&str, &'static str, usize)> {
    blocks(frame)
        .into_iter()
        .filter(|b| b.0 == 2)
        .map(|(_, name, p)| (name, p.vtk_type(), p.components()))
        .collect()
}

/// Writes `frame` as a VTU file at `path` (atomically).
pub fn write_vtu(path: &Path, frame: &Frame) -> Result<(), OutputError> {
    frame.validate().map_err(|e| OutputError::Invalid { path: path.to_path_buf(), reason: e.to_string() })?;
    let n = frame.len();
    let blocks = blocks(frame);

    let mut xml = String::new();
    let mut offset = 0usize;
    let mut array_tag = |xml: &mut String, name: &str, p: &Payload| {
        let _ = writeln!(
            xml,
            "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
            p.vtk_type(),
            xml_attr(name),
            p.components(),
        );
        offset += 8 + p.byte_len();
    };

    xml.push_str("<?xml version=\"1.0\"?>\n");
    xml.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    let phases: Vec<String> = frame.phase_names.iter().enumerate().map(|(i, s)| format!("{i}={s}")).collect();
    let units: Vec<String> = frame.fields.iter().map(|f| format!("{} [{}]", f.name, f.unit)).collect();
    let _ = writeln!(
        xml,
        "  <!-- {} -->",
        xml_comment(&format!(
            "terrasph frame {}, step {}, t = {} s; phases: {}; units: Points [m], {}{}",
            frame.index,
            frame.step,
            Num(frame.time),
            phases.join(", "),
            units.join(", "),
            if frame.fields.iter().any(|f| matches!(f.data, FieldData::SymTensor(_))) {
                "; tensor order xx,yy,zz,xy,yz,xz"
            } else {
                ""
            }
        ))
    );
    xml.push_str("  <UnstructuredGrid>\n");
    push_time_value(&mut xml, frame.time);
    let _ = writeln!(xml, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    for (section, open, close) in [
        (0u8, "      <Points>\n".to_string(), "      </Points>\n"),
        (1, "      <Cells>\n".to_string(), "      </Cells>\n"),
        (
            2,
            match frame.field("velocity") {
                Some(f) if matches!(f.data, FieldData::Vector(_)) => {
                    "      <PointData Vectors=\"velocity\">\n".to_string()
                }
                _ => "      <PointData>\n".to_string(),
            },
            "      </PointData>\n",
        ),
    ] {
        xml.push_str(&open);
        for (s, name, p) in &blocks {
            if *s == section {
                array_tag(&mut xml, name, p);
            }
        }
        xml.push_str(close);
    }
    xml.push_str("    </Piece>\n");
    xml.push_str("  </UnstructuredGrid>\n");
    xml.push_str("  <AppendedData encoding=\"raw\">\n   _");

    atomic_write_with(path, |w| {
        w.write_all(xml.as_bytes())?;
        for (_, _, p) in &blocks {
            p.write(w)?;
        }
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
    })
}

// ---------------------------------------------------------------- reader

/// A start or end tag: name (with a leading `/` for end tags) and the raw
/// attribute text.
pub(crate) fn tags(xml: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        rest = &rest[start..];
        let skip_to = |rest: &str, end: &str| rest.find(end).map(|i| i + end.len());
        let end = if rest.starts_with("<!--") {
            match skip_to(rest, "-->") {
                Some(e) => {
                    rest = &rest[e..];
                    continue;
                }
                None => break,
            }
        } else {
            match rest.find('>') {
                Some(e) => e,
                None => break,
            }
        };
        let inner = rest[1..end].trim_end_matches('/');
        rest = &rest[end + 1..];
        if inner.starts_with('?') {
            continue;
        }
        let split = inner.find(|c: char| c.is_whitespace()).unwrap_or(inner.len());
        out.push((&inner[..split], &inner[split..]));
    }
    out
}

/// The value of attribute `key` in raw attribute text.
pub(crate) fn attr(attrs: &str, key: &str) -> Option<String> {
    let mut rest = attrs;
    loop {
        rest = rest.trim_start();
        let eq = rest.find('=')?;
        let k = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let quote = after.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let close = after[1..].find(quote)? + 1;
        if k == key {
            return Some(
                after[1..close]
                    .replace("&quot;", "\"")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&apos;", "'")
                    .replace("&amp;", "&"),
            );
        }
        rest = &after[close + 1..];
    }
}

/// Reads a `.vtu` file written by [`write_vtu`] (appended raw encoding,
/// UInt64 headers, little endian). Returns the point coordinates \[m\] and the
/// PointData arrays as `(name, components, values)`, values flattened
/// tuple by tuple and converted to `f64` (exact for all types this crate
/// writes).
pub fn read_vtu_points(path: &Path) -> Result<(Vec<[f64; 3]>, Vec<(String, usize, Vec<f64>)>), OutputError> {
    let bytes = fs::read(path).map_err(|error| OutputError::Read { path: path.to_path_buf(), error })?;
    parse_vtu(&bytes).map_err(|reason| OutputError::Parse { path: path.to_path_buf(), reason })
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn parse_vtu(bytes: &[u8]) -> Result<(Vec<[f64; 3]>, Vec<(String, usize, Vec<f64>)>), String> {
    let app = find(bytes, b"<AppendedData").ok_or("no <AppendedData> element")?;
    let gt = app + find(&bytes[app..], b">").ok_or("unterminated <AppendedData> tag")?;
    let under = gt + find(&bytes[gt..], b"_").ok_or("no '_' marker in <AppendedData>")?;
    let data = &bytes[under + 1..];
    let header = std::str::from_utf8(&bytes[..app]).map_err(|_| "XML header is not UTF-8")?;

    let mut n_points: Option<usize> = None;
    let mut section = "";
    let mut points = Vec::new();
    let mut arrays = Vec::new();
    for (name, attrs) in tags(header) {
        match name {
            "VTKFile" => {
                let check = |key: &str, want: &str| match attr(attrs, key) {
                    Some(v) if v == want => Ok(()),
                    v => Err(format!("VTKFile {key} is {v:?}, expected {want:?}")),
                };
                check("type", "UnstructuredGrid")?;
                check("byte_order", "LittleEndian")?;
                check("header_type", "UInt64")?;
            }
            "Piece" => {
                let v = attr(attrs, "NumberOfPoints").ok_or("Piece without NumberOfPoints")?;
                n_points = Some(v.parse().map_err(|_| format!("bad NumberOfPoints {v:?}"))?);
            }
            "Points" | "Cells" | "PointData" | "CellData" | "FieldData" => section = name,
            n if n.starts_with('/') => section = "",
            "DataArray" if section == "Points" || section == "PointData" => {
                let n = n_points.ok_or("DataArray outside a Piece")?;
                let array_name = attr(attrs, "Name").unwrap_or_default();
                if attr(attrs, "format").as_deref() != Some("appended") {
                    return Err(format!("array {array_name:?} is not in appended format"));
                }
                let comps: usize = attr(attrs, "NumberOfComponents")
                    .unwrap_or_else(|| "1".into())
                    .parse()
                    .map_err(|_| format!("bad NumberOfComponents of {array_name:?}"))?;
                let offset: usize = attr(attrs, "offset")
                    .ok_or_else(|| format!("array {array_name:?} has no offset"))?
                    .parse()
                    .map_err(|_| format!("bad offset of {array_name:?}"))?;
                let ty = attr(attrs, "type").unwrap_or_default();
                let count = n.checked_mul(comps).ok_or("array size overflows")?;
                let values =
                    read_block(data, offset, &ty, count).map_err(|e| format!("array {array_name:?}: {e}"))?;
                if section == "Points" {
                    if comps != 3 {
                        return Err(format!("Points have {comps} components, expected 3"));
                    }
                    points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
                } else {
                    arrays.push((array_name, comps, values));
                }
            }
            _ => {}
        }
    }
    if n_points.is_none() {
        return Err("no <Piece> element".into());
    }
    Ok((points, arrays))
}

/// Decodes `count` values of VTK type `ty` from the block at `offset`.
fn read_block(data: &[u8], offset: usize, ty: &str, count: usize) -> Result<Vec<f64>, String> {
    let head = data
        .get(offset..offset.saturating_add(8))
        .ok_or_else(|| format!("offset {offset} is past the end of the data"))?;
    let len = u64::from_le_bytes(head.try_into().expect("8 bytes")) as usize;
    let size = match ty {
        "Float64" | "Int64" | "UInt64" => 8,
        "Float32" | "Int32" | "UInt32" => 4,
        "Int16" | "UInt16" => 2,
        "Int8" | "UInt8" => 1,
        _ => return Err(format!("unsupported type {ty:?}")),
    };
    if Some(len) != count.checked_mul(size) {
        return Err(format!("block has {len} bytes, expected {count} x {size}"));
    }
    let body = data
        .get(offset + 8..(offset + 8).saturating_add(len))
        .ok_or("block runs past the end of the data")?;
    Ok(body
        .chunks_exact(size)
        .map(|c| {
            let mut b = [0u8; 8];
            b[..size].copy_from_slice(c);
            match ty {
                "Float64" => f64::from_le_bytes(b),
                "Int64" => i64::from_le_bytes(b) as f64,
                "UInt64" => u64::from_le_bytes(b) as f64,
                "Float32" => f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
                "Int32" => i32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
                "UInt32" => u32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
                "Int16" => i16::from_le_bytes(c.try_into().expect("2 bytes")) as f64,
                "UInt16" => u16::from_le_bytes(c.try_into().expect("2 bytes")) as f64,
                "Int8" => c[0] as i8 as f64,
                _ => c[0] as f64,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_and_tags() {
        let t = tags("<?xml version=\"1.0\"?><!-- x <y> --><A b=\"1\" c='x &amp; y'/><B></B>");
        assert_eq!(t.len(), 3);
        assert_eq!(t[0].0, "A");
        assert_eq!(attr(t[0].1, "b").as_deref(), Some("1"));
        assert_eq!(attr(t[0].1, "c").as_deref(), Some("x & y"));
        assert_eq!(attr(t[0].1, "d"), None);
        assert_eq!(t[2].0, "/B");
    }

    #[test]
    fn comment_never_contains_double_dash() {
        assert!(!xml_comment("a--b---").contains("--"));
        assert!(!xml_comment("a-").ends_with('-'));
    }
}
