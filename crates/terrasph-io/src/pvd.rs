//! ParaView collection file (`series.pvd`) listing the frames with times.

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use crate::OutputError;
use crate::atomic::atomic_write;
use crate::csv_frame::Num;

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Writes a `.pvd` collection at `path` (atomically) with one `DataSet`
/// per entry `(time [s], file)`; `file` is relative to the `.pvd`'s folder,
/// e.g. `vtu/frame_000012.vtu`.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<(), OutputError> {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            xml,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
            Num(*t),
            xml_attr(file)
        );
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    atomic_write(path, xml.as_bytes())
}

/// Reads a `.pvd` written by [`write_pvd`]: the `(timestep, file)` of every
/// `DataSet`, in file order.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, OutputError> {
    let text =
        fs::read_to_string(path).map_err(|error| OutputError::Read { path: path.to_path_buf(), error })?;
    let parse = |reason: String| OutputError::Parse { path: path.to_path_buf(), reason };
    if !text.contains("type=\"Collection\"") {
        return Err(parse("not a VTK Collection file".into()));
    }
    let get = |tag: &str, key: &str| -> Option<String> {
        let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
        let len = tag[start..].find('"')?;
        Some(
            tag[start..start + len]
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&"),
        )
    };
    let mut out = Vec::new();
    for chunk in text.split("<DataSet").skip(1) {
        let tag = &chunk[..chunk.find('>').unwrap_or(chunk.len())];
        let t = get(tag, "timestep").ok_or_else(|| parse("DataSet without timestep".into()))?;
        let t: f64 = t.parse().map_err(|_| parse(format!("bad timestep {t:?}")))?;
        let file = get(tag, "file").ok_or_else(|| parse("DataSet without file".into()))?;
        out.push((t, file));
    }
    Ok(out)
}
