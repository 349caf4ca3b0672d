//! Atomic file replacement: write `name.tmp`, sync, rename over `name`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::OutputError;

/// Writes `bytes` to `path` atomically: the data goes to `path.tmp` in the
/// same folder, is flushed and synced to disk, and is then renamed over
/// `path`. Readers see either the old or the new file, never a partial one.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    atomic_write_with(path, |w| w.write_all(bytes))
}

/// Writes `value` as pretty-printed JSON (with a trailing newline) to
/// `path`, atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), OutputError> {
    let mut bytes = serde_json::to_vec_pretty(value)
        .map_err(|error| OutputError::Json { path: path.to_path_buf(), error })?;
    bytes.push(b'\n');
    atomic_write(path, &bytes)
}

/// Like [`atomic_write`], but streams the content through a buffered writer
/// so large frames need not be assembled in memory first.
pub(crate) fn atomic_write_with<F>(path: &Path, write: F) -> Result<(), OutputError>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let err = |error| OutputError::Write { path: path.to_path_buf(), error };
    let tmp = tmp_path(path).map_err(err)?;
    let result = (|| {
        let mut w = BufWriter::with_capacity(1 << 16, File::create(&tmp)?);
        write(&mut w)?;
        let file = w.into_inner().map_err(io::IntoInnerError::into_error)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if let Err(error) = result {
        let _ = fs::remove_file(&tmp);
        return Err(err(error));
    }
    sync_parent(path);
    Ok(())
}

/// `dir/name` -> `dir/name.tmp`.
fn tmp_path(path: &Path) -> io::Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp = name.to_os_string();
    tmp.push(".tmp");
    Ok(path.with_file_name(tmp))
}

/// Best effort: make the rename itself durable by syncing the folder.
fn sync_parent(path: &Path) {
    #[cfg(unix)]
    if let Some(dir) = path.parent() {
        let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}
