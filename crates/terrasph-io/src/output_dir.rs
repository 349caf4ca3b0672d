//! The run's output folder: frames in `vtu/` and `csv/`, `series.pvd`
//! and the `frames.csv` index.

use std::fmt::Write as _;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::csv_frame::Num;
use crate::{
    Frame, OutputError, PieceDir, atomic_write, piece_file, write_csv_frame, write_pvd, write_pvtu, write_vtu,
};

/// Which per-frame formats to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Formats {
    /// Write `vtu/frame_NNNNNN.vtu` and `series.pvd`.
    pub vtu: bool,
    /// Write `csv/frame_NNNNNN.csv`.
    pub csv: bool,
}

impl Default for Formats {
    /// Both formats.
    fn default() -> Self {
        Formats { vtu: true, csv: true }
    }
}

/// One row of `frames.csv`.
#[derive(Debug, Clone)]
struct FrameRow {
    index: usize,
    step: u64,
    time: f64,
    vtu: String,
    csv: String,
}

impl FrameRow {
    /// The file stem (`frame_000012`) and the row, without files yet, of `frame`.
    fn of(frame: &Frame) -> (String, FrameRow) {
        let row = FrameRow {
            index: frame.index,
            step: frame.step,
            time: frame.time,
            vtu: String::new(),
            csv: String::new(),
        };
        (format!("frame_{:06}", frame.index), row)
    }
}

/// An output folder for one run.
///
/// Layout: `vtu/frame_000012.vtu`, `csv/frame_000012.csv`, `series.pvd`
/// (ParaView collection of the VTU frames) and `frames.csv`
/// (`frame,step,t,vtu,csv`, t in seconds, one row per frame written).
#[derive(Debug)]
pub struct OutputDir {
    root: PathBuf,
    formats: Formats,
    rows: Vec<FrameRow>,
}

const INDEX: &str = "frames.csv";
const PVD: &str = "series.pvd";
const PROBE: &str = ".terrasph-write-probe";

/// `true` for `frame_<digits>.<ext>` and `frame_<digits>.<ext>.tmp`, and for a rank's piece
/// `frame_<digits>_r<digits>.<ext>` (and its `.tmp`).
fn is_frame_file(name: &str, ext: &str) -> bool {
    let digits = |d: &str| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit());
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    name.strip_prefix("frame_")
        .and_then(|s| s.strip_suffix(ext))
        .and_then(|s| s.strip_suffix('.'))
        .is_some_and(|d| match d.split_once("_r") {
            Some((frame, rank)) => digits(frame) && digits(rank),
            None => digits(d),
        })
}

fn remove_file(path: &Path) -> Result<(), OutputError> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => {
            Err(OutputError::Remove { path: path.to_path_buf(), error: e })
        }
        _ => Ok(()),
    }
}

/// Removes this crate's frame files from `dir` (nothing else), then `dir`
/// itself if it is left empty.
fn clear_frames(dir: &Path, ext: &str) -> Result<(), OutputError> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(error) => {
            return Err(OutputError::Read { path: dir.to_path_buf(), error });
        }
    };
    for entry in entries {
        let entry = entry.map_err(|error| OutputError::Read { path: dir.to_path_buf(), error })?;
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && entry.file_name().to_str().is_some_and(|n| is_frame_file(n, ext)) {
            remove_file(&entry.path())?;
        }
    }
    let _ = fs::remove_dir(dir); // fails (harmlessly) if anything else is left
    Ok(())
}

impl OutputDir {
    /// Creates the output folder `path` (with parents), checks that it is
    /// writable, and creates `vtu/` and/or `csv/` as selected by `formats`.
    ///
    /// If `path` holds an earlier run (a `frames.csv` or `series.pvd`),
    /// its frame files are removed first — `frames.csv`, `series.pvd`,
    /// `vtu/frame_*.vtu`, `vtu/frame_*.pvtu` and their pieces `vtu/frame_*_r*.vtu`,
    /// `csv/frame_*.csv` — so runs never mix. Nothing
    /// else in the folder is touched.
    pub fn create(path: &Path, formats: Formats) -> Result<OutputDir, OutputError> {
        let mkdir = |p: &Path| {
            fs::create_dir_all(p).map_err(|error| OutputError::CreateDir { path: p.to_path_buf(), error })
        };
        mkdir(path)?;
        let probe = path.join(PROBE);
        fs::write(&probe, b"probe")
            .and_then(|()| fs::remove_file(&probe))
            .map_err(|error| OutputError::NotWritable { path: path.to_path_buf(), error })?;

        if path.join(INDEX).is_file() || path.join(PVD).is_file() {
            for name in [INDEX, PVD, "frames.csv.tmp", "series.pvd.tmp"] {
                remove_file(&path.join(name))?;
            }
            clear_frames(&path.join("vtu"), "pvtu")?;
            clear_frames(&path.join("vtu"), "vtu")?;
            clear_frames(&path.join("csv"), "csv")?;
        }
        if formats.vtu {
            mkdir(&path.join("vtu"))?;
        }
        if formats.csv {
            mkdir(&path.join("csv"))?;
        }
        Ok(OutputDir { root: path.to_path_buf(), formats, rows: Vec::new() })
    }

    /// Writes one frame: `vtu/frame_NNNNNN.vtu` and/or
    /// `csv/frame_NNNNNN.csv` (NNNNNN = `frame.index`), then rewrites
    /// `series.pvd` and `frames.csv`. All writes are atomic. Writing the
    /// same index again replaces that frame's entry.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        let (name, mut row) = FrameRow::of(frame);
        if self.formats.vtu {
            row.vtu = format!("vtu/{name}.vtu");
            write_vtu(&self.root.join(&row.vtu), frame)?;
        }
        if self.formats.csv {
            row.csv = format!("csv/{name}.csv");
            write_csv_frame(&self.root.join(&row.csv), frame)?;
        }
        self.list(row)
    }

    /// Writes one frame of a decomposed run of `ranks` ranks, once every rank has written its
    /// piece of it ([`PieceDir::write`]; `piece` is one of them, for the array names and the
    /// clock): `vtu/frame_NNNNNN.pvtu` over the pieces, and `csv/frame_NNNNNN.csv` from
    /// `whole` (every rank's particles, gathered: required when CSV is on), then rewrites
    /// `series.pvd` (which lists the `.pvtu`) and `frames.csv`. All writes are atomic.
    pub fn write_parallel_frame(
        &mut self,
        piece: &Frame,
        ranks: usize,
        whole: Option<&Frame>,
    ) -> Result<(), OutputError> {
        let (name, mut row) = FrameRow::of(piece);
        if self.formats.vtu {
            row.vtu = format!("vtu/{name}.pvtu");
            let sources: Vec<String> = (0..ranks).map(|r| piece_file(piece.index, r)).collect();
            write_pvtu(&self.root.join(&row.vtu), piece, &sources)?;
        }
        if self.formats.csv {
            row.csv = format!("csv/{name}.csv");
            let path = self.root.join(&row.csv);
            let whole = whole.ok_or_else(|| OutputError::Invalid {
                path: path.clone(),
                reason: "a decomposed run's CSV frame needs every rank's particles".into(),
            })?;
            write_csv_frame(&path, whole)?;
        }
        self.list(row)
    }

    /// Lists `row` (replacing a row of the same index) and rewrites the index files.
    fn list(&mut self, row: FrameRow) -> Result<(), OutputError> {
        match self.rows.iter_mut().find(|r| r.index == row.index) {
            Some(r) => *r = row,
            None => self.rows.push(row),
        }
        self.write_index()
    }

    /// Where this folder's ranks write their pieces of a decomposed run's VTU frames.
    pub fn pieces(&self) -> PieceDir {
        PieceDir::new(&self.root)
    }

    /// Rewrites `series.pvd` (with VTU) and `frames.csv` from the rows, atomically.
    fn write_index(&self) -> Result<(), OutputError> {
        if self.formats.vtu {
            let entries: Vec<(f64, String)> = self.rows.iter().map(|r| (r.time, r.vtu.clone())).collect();
            write_pvd(&self.root.join(PVD), &entries)?;
        }
        let mut index = String::from("frame,step,t,vtu,csv\n");
        for r in &self.rows {
            let _ = writeln!(index, "{},{},{},{},{}", r.index, r.step, Num(r.time), r.vtu, r.csv);
        }
        atomic_write(&self.root.join(INDEX), index.as_bytes())
    }

    /// Reopens the output folder of an interrupted run to continue it (checkpoint resume):
    /// keeps the first `keep` frames listed in `frames.csv` (their files must exist) and
    /// drops the rows after them, which the resumed run writes again. Nothing is removed
    /// from disk; `frames.csv` and `series.pvd` are rewritten at once, atomically.
    pub fn resume(path: &Path, formats: Formats, keep: usize) -> Result<OutputDir, OutputError> {
        let index = path.join(INDEX);
        let parse = |reason: String| OutputError::Parse { path: index.clone(), reason };
        let text = match fs::read_to_string(&index) {
            Ok(t) => t,
            Err(e) if e.kind() == io::ErrorKind::NotFound && keep == 0 => String::new(),
            Err(error) => return Err(OutputError::Read { path: index.clone(), error }),
        };
        let mut lines = text.lines();
        if keep > 0 && lines.next() != Some("frame,step,t,vtu,csv") {
            return Err(parse("the header is not `frame,step,t,vtu,csv`".into()));
        }
        let mut rows = Vec::new();
        for (n, line) in lines.enumerate() {
            if rows.len() == keep {
                break;
            }
            let bad = || parse(format!("row {} `{line}` is malformed", n + 1));
            let cols: Vec<&str> = line.split(',').collect();
            if cols.len() != 5 {
                return Err(bad());
            }
            let row = FrameRow {
                index: cols[0].parse().map_err(|_| bad())?,
                step: cols[1].parse().map_err(|_| bad())?,
                time: cols[2].parse().map_err(|_| bad())?,
                vtu: cols[3].to_string(),
                csv: cols[4].to_string(),
            };
            for file in [&row.vtu, &row.csv] {
                if !file.is_empty() && !path.join(file).is_file() {
                    return Err(parse(format!("frame {} lists {file}, which is missing", row.index)));
                }
            }
            if row.vtu.ends_with(".pvtu") {
                for piece in crate::pvtu_pieces(&path.join(&row.vtu))? {
                    if !piece.is_file() {
                        let file = &row.vtu;
                        return Err(parse(format!(
                            "frame {} lists {file}, whose piece {} is missing",
                            row.index,
                            piece.display()
                        )));
                    }
                }
            }
            rows.push(row);
        }
        if rows.len() < keep {
            return Err(parse(format!("it lists {} frames; the checkpoint needs {keep}", rows.len())));
        }
        for (sub, on) in [("vtu", formats.vtu), ("csv", formats.csv)] {
            if on {
                let p = path.join(sub);
                fs::create_dir_all(&p).map_err(|error| OutputError::CreateDir { path: p, error })?;
            }
        }
        let dir = OutputDir { root: path.to_path_buf(), formats, rows };
        dir.write_index()?;
        Ok(dir)
    }

    /// The output folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// The selected formats.
    pub fn formats(&self) -> Formats {
        self.formats
    }

    /// Number of frames written (rows in `frames.csv`).
    pub fn frame_count(&self) -> usize {
        self.rows.len()
    }
}

#[cfg(test)]
mod tests {
    use super::is_frame_file;

    #[test]
    fn frame_file_names() {
        assert!(is_frame_file("frame_000012.vtu", "vtu"));
        assert!(is_frame_file("frame_1234567.vtu.tmp", "vtu"));
        assert!(!is_frame_file("frame_.vtu", "vtu"));
        assert!(!is_frame_file("frame_0001.csv", "vtu"));
        assert!(!is_frame_file("frame_00a1.vtu", "vtu"));
        assert!(!is_frame_file("my_frame_0001.vtu", "vtu"));
        assert!(is_frame_file("frame_000012_r1.vtu", "vtu"));
        assert!(is_frame_file("frame_000012_r13.vtu.tmp", "vtu"));
        assert!(is_frame_file("frame_000012.pvtu", "pvtu"));
        assert!(!is_frame_file("frame_000012_r.vtu", "vtu"));
        assert!(!is_frame_file("frame_000012_x1.vtu", "vtu"));
        assert!(!is_frame_file("frame_000012.pvtu", "vtu"));
    }
}
