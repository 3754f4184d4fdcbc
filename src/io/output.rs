//! Output files that are complete or absent: [`AtomicFile`] (a temporary file in the target's
//! folder, renamed into place by [`AtomicFile::commit`], removed when dropped uncommitted),
//! [`Output`] (an atomic file, or `-` for stdout), a process-wide registry of unfinished
//! temporary files for signal handlers ([`remove_unfinished`]), and the check that no output
//! path is given twice or equals an input ([`check_paths`]).
//!
//! Every write, flush, sync and rename error becomes [`Error::Io`] naming the file the user gave
//! (never the temporary name), so a full disk reads `out.csv: No space left on device (os error
//! 28)`.
//!
//! # Which files are written atomically
//! A path that does not exist yet, or names a regular file (or a symbolic link to one), is
//! written to `.<stem>.<pid>.<n>.tmp.<ext>` in the same folder (the extension last, for writers
//! that choose a format from it) and renamed onto the path by `commit`
//! (after `flush` and `fsync`, so a crash after the rename leaves the complete file). The
//! existing file's permissions are kept. A path that names something else — a character device
//! such as `/dev/null` or `/dev/full`, a FIFO, a socket — is written directly (a rename there
//! would replace the device); its write errors are still mapped to [`Error::Io`].
//!
//! # Signals
//! The library installs no signal handler. A binary that wants Ctrl-C and SIGTERM to leave no
//! partial files calls [`remove_unfinished`] from its handler **thread** (the `ctrlc` and
//! `signal-hook` crates run handlers on a normal thread; a raw async-signal handler must not take
//! the registry's lock) and then exits. Files already committed stay.
//!
//! ```
//! use std::io::Write;
//! use vorocosm::io::output::AtomicFile;
//! let dir = std::env::temp_dir().join(format!("vorocosm-doc-output-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("table.csv");
//! let mut f = AtomicFile::create(&path).unwrap();
//! writeln!(f, "a,b").unwrap();
//! assert!(!path.exists()); // nothing at the final path until commit
//! f.commit().unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Size of the write buffer of an output file (bytes).
const BUFFER_BYTES: usize = 1 << 17;

/// Temporary files not yet committed or removed: (registration id, path).
static UNFINISHED: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

fn registry() -> std::sync::MutexGuard<'static, Vec<(u64, PathBuf)>> {
    // A panic while holding the lock cannot leave the vector inconsistent (push/retain only).
    UNFINISHED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every registered temporary file that was neither committed nor dropped yet, and
/// returns how many were removed. Meant for a Ctrl-C/SIGTERM handler thread just before the
/// process exits (see the module docs); a file removed here cannot be committed any more.
pub fn remove_unfinished() -> usize {
    let paths: Vec<PathBuf> = registry().drain(..).map(|(_, p)| p).collect();
    paths
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count()
}

/// The temporary paths currently registered (for tests and diagnostics).
pub fn unfinished_paths() -> Vec<PathBuf> {
    registry().iter().map(|(_, p)| p.clone()).collect()
}

fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An output file that appears at its path complete or not at all.
///
/// Implements [`Write`] (buffered) and [`Seek`] (for formats that patch their header at the end,
/// such as FITS). Plain `write` calls return `std::io::Error`; [`AtomicFile::commit`] and
/// [`AtomicFile::io_error`] give the crate's [`Error::Io`] naming the final path.
///
/// Dropping an uncommitted file removes its temporary file (on error paths and panics alike).
#[derive(Debug)]
pub struct AtomicFile {
    /// The path the user asked for (what error messages name).
    path: PathBuf,
    /// Where the data goes until commit (`None`: written in place, e.g. a device).
    tmp: Option<PathBuf>,
    /// The rename target (the path, or the regular file a symbolic link points to).
    target: PathBuf,
    /// Permissions of the file being replaced.
    keep_permissions: Option<std::fs::Permissions>,
    w: Option<BufWriter<File>>,
    reg: Option<u64>,
    /// The first write error, if any: a file that failed a write can never be committed, even
    /// if the caller ignored the error.
    failed: Option<(std::io::ErrorKind, String)>,
}

impl AtomicFile {
    /// Creates the temporary file next to `path` (or opens a device/FIFO directly).
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` if the folder does not exist or is not writable, or `path` is
    /// a directory.
    pub fn create(path: impl AsRef<Path>) -> Result<AtomicFile> {
        let path = path.as_ref().to_path_buf();
        let meta = std::fs::metadata(&path).ok();
        if let Some(m) = &meta {
            if m.is_dir() {
                return Err(io_error(
                    &path,
                    std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory"),
                ));
            }
            if !m.is_file() {
                // A device, FIFO or socket: write in place.
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&path)
                    .map_err(|e| io_error(&path, e))?;
                return Ok(AtomicFile {
                    target: path.clone(),
                    path,
                    tmp: None,
                    keep_permissions: None,
                    w: Some(BufWriter::with_capacity(BUFFER_BYTES, f)),
                    reg: None,
                    failed: None,
                });
            }
        }
        // Rename onto the file a symbolic link points to, not over the link.
        let is_link = std::fs::symlink_metadata(&path)
            .map(|m| m.file_type().is_symlink())
            .unwrap_or(false);
        let target = if is_link && meta.is_some() {
            std::fs::canonicalize(&path).map_err(|e| io_error(&path, e))?
        } else {
            path.clone()
        };
        let name = target
            .file_name()
            .ok_or_else(|| {
                io_error(
                    &path,
                    std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
                )
            })?
            .to_string_lossy()
            .into_owned();
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        // The extension stays last (`.fig.123.0.tmp.png`): writers such as plotters choose the
        // format from it.
        let pid = std::process::id();
        let tmp = match name.rsplit_once('.') {
            Some((stem, ext)) if !stem.is_empty() && !ext.is_empty() => {
                dir.join(format!(".{stem}.{pid}.{id}.tmp.{ext}"))
            }
            _ => dir.join(format!(".{name}.{pid}.{id}.tmp")),
        };
        // Register before creating, so a signal between the two cannot leave the file unknown.
        registry().push((id, tmp.clone()));
        let f = match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => f,
            Err(e) => {
                registry().retain(|(i, _)| *i != id);
                return Err(io_error(&path, e));
            }
        };
        Ok(AtomicFile {
            path,
            tmp: Some(tmp),
            target,
            keep_permissions: meta.map(|m| m.permissions()),
            w: Some(BufWriter::with_capacity(BUFFER_BYTES, f)),
            reg: Some(id),
            failed: None,
        })
    }

    /// The path the file will have (as given to [`AtomicFile::create`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary path while uncommitted (`None` for a device written in place).
    pub fn temp_path(&self) -> Option<&Path> {
        self.tmp.as_deref()
    }

    /// Maps an I/O error of this file to [`Error::Io`] naming its final path.
    pub fn io_error(&self, source: std::io::Error) -> Error {
        io_error(&self.path, source)
    }

    fn writer(&mut self) -> std::io::Result<&mut BufWriter<File>> {
        self.w
            .as_mut()
            .ok_or_else(|| std::io::Error::other("output file already finished"))
    }

    /// Flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path (a full disk shows here at the latest); the temporary file
    /// is removed.
    pub fn commit(mut self) -> Result<()> {
        let r = self.finish();
        if r.is_err() {
            self.discard();
        }
        r
    }

    fn finish(&mut self) -> Result<()> {
        let path = self.path.clone();
        if let Some((kind, msg)) = &self.failed {
            return Err(io_error(&path, std::io::Error::new(*kind, msg.clone())));
        }
        let w = self.w.take().ok_or_else(|| {
            io_error(&path, std::io::Error::other("output file already finished"))
        })?;
        let f = w
            .into_inner()
            .map_err(|e| io_error(&path, e.into_error()))?;
        let Some(tmp) = self.tmp.clone() else {
            // In place (a device): nothing to rename; sync is meaningless for most devices.
            return Ok(());
        };
        f.sync_all().map_err(|e| io_error(&path, e))?;
        drop(f);
        if let Some(p) = self.keep_permissions.take() {
            std::fs::set_permissions(&tmp, p).map_err(|e| io_error(&path, e))?;
        }
        std::fs::rename(&tmp, &self.target).map_err(|e| io_error(&path, e))?;
        self.tmp = None;
        if let Some(id) = self.reg.take() {
            registry().retain(|(i, _)| *i != id);
        }
        Ok(())
    }

    /// Removes the temporary file (what dropping does).
    fn discard(&mut self) {
        self.w = None;
        if let Some(tmp) = self.tmp.take() {
            let _ = std::fs::remove_file(tmp);
        }
        if let Some(id) = self.reg.take() {
            registry().retain(|(i, _)| *i != id);
        }
    }
}

impl AtomicFile {
    fn note<T>(&mut self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r {
            if self.failed.is_none() {
                // The OS error text without the "(os error N)" decoration is kept by Display.
                let msg = match e.raw_os_error() {
                    Some(code) => std::io::Error::from_raw_os_error(code).to_string(),
                    None => e.to_string(),
                };
                self.failed = Some((e.kind(), msg));
            }
        }
        r
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.writer().and_then(|w| w.write(buf));
        self.note(r)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        let r = self.writer().and_then(|w| w.write_all(buf));
        self.note(r)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.writer().and_then(|w| w.flush());
        self.note(r)
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        let r = self.writer().and_then(|w| w.seek(pos));
        self.note(r)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        self.discard();
    }
}

/// Where an output goes: an [`AtomicFile`], or standard output for the path `-`.
///
/// Standard output is buffered and locked for the writer's lifetime; [`Output::commit`] flushes
/// it. A closed pipe shows as an [`Error::Io`] whose source has kind
/// [`std::io::ErrorKind::BrokenPipe`] ([`Error::is_broken_pipe`]): a CLI ends quietly on it.
#[derive(Debug)]
pub enum Output {
    /// A file written atomically.
    File(AtomicFile),
    /// Standard output (`-`).
    Stdout(BufWriter<std::io::StdoutLock<'static>>),
}

/// The path that means standard output.
pub const STDOUT_PATH: &str = "-";

/// Whether `path` is `-` (standard output / input).
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == STDOUT_PATH
}

impl Output {
    /// Opens `path` (`-` = standard output).
    ///
    /// # Errors
    /// As [`AtomicFile::create`].
    pub fn create(path: impl AsRef<Path>) -> Result<Output> {
        let path = path.as_ref();
        if is_stdio(path) {
            Ok(Output::Stdout(BufWriter::with_capacity(
                BUFFER_BYTES,
                std::io::stdout().lock(),
            )))
        } else {
            AtomicFile::create(path).map(Output::File)
        }
    }

    /// The path messages name (`-` for standard output).
    pub fn path(&self) -> &Path {
        match self {
            Output::File(f) => f.path(),
            Output::Stdout(_) => Path::new(STDOUT_PATH),
        }
    }

    /// Whether this is standard output.
    pub fn is_stdout(&self) -> bool {
        matches!(self, Output::Stdout(_))
    }

    /// Maps an I/O error to [`Error::Io`] naming this output.
    pub fn io_error(&self, source: std::io::Error) -> Error {
        io_error(self.path(), source)
    }

    /// Commits the file, or flushes standard output.
    ///
    /// # Errors
    /// [`Error::Io`] naming the output.
    pub fn commit(self) -> Result<()> {
        match self {
            Output::File(f) => f.commit(),
            Output::Stdout(mut w) => w.flush().map_err(|e| io_error(Path::new(STDOUT_PATH), e)),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::File(f) => f.write(buf),
            Output::Stdout(w) => w.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match self {
            Output::File(f) => f.write_all(buf),
            Output::Stdout(w) => w.write_all(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::File(f) => f.flush(),
            Output::Stdout(w) => w.flush(),
        }
    }
}

/// Writes a whole file atomically: `fill` writes the content, then the file is committed.
///
/// # Errors
/// [`Error::Io`] naming `path` for write errors of `fill` and for the commit; errors returned by
/// `fill` itself are passed through (the temporary file is removed in every case).
pub fn write_atomic(
    path: impl AsRef<Path>,
    fill: impl FnOnce(&mut AtomicFile) -> Result<()>,
) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    fill(&mut f)?;
    f.commit()
}

/// Writes a file atomically through a writer that takes a path (plotters, an external tool):
/// `write(tmp)` writes the content to `tmp` (the temporary path, with the target's extension
/// last; for a device, the device itself), then the file is committed.
///
/// # Errors
/// As [`write_atomic`]; errors returned by `write` are passed through (the temporary file is
/// removed).
pub fn write_via_path(
    path: impl AsRef<Path>,
    write: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    let f = AtomicFile::create(path)?;
    let target = f.temp_path().unwrap_or(f.path()).to_path_buf();
    write(&target)?;
    f.commit()
}

/// An absolute, lexically normalised form of `p` (parent resolved through the file system when
/// it exists, so `./a/../x.csv` and `x.csv` compare equal).
fn normalise(p: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(p) {
        return c;
    }
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    match (abs.parent(), abs.file_name()) {
        (Some(dir), Some(name)) => std::fs::canonicalize(dir)
            .map(|d| d.join(name))
            .unwrap_or(abs.clone()),
        _ => abs,
    }
}

/// Whether two paths name the same file (same device and inode when both exist, else the same
/// normalised path).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            // Devices such as /dev/null may legitimately receive several outputs.
            if !ma.is_file() || !mb.is_file() {
                return false;
            }
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
    }
    normalise(a) == normalise(b)
}

/// Refuses an output path given twice, or equal to an input path, before anything is written.
///
/// `outputs` and `inputs` are `(option name, path)` pairs, e.g. `("--out", p)`. `-` may appear
/// once among the outputs (two outputs on standard output would interleave); `-` inputs are
/// ignored. Character devices such as `/dev/null` may be given several times.
///
/// # Errors
/// [`Error::PathConflict`] naming both options and the path.
///
/// ```
/// use std::path::Path;
/// use vorocosm::io::output::check_paths;
/// let (a, b) = (Path::new("x.csv"), Path::new("./x.csv"));
/// assert!(check_paths(&[("--out", a), ("--faces", b)], &[]).is_err());
/// assert!(check_paths(&[("--out", a)], &[("--seeds", Path::new("s.csv"))]).is_ok());
/// ```
pub fn check_paths(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (na, pa)) in outputs.iter().enumerate() {
        for (nb, pb) in &outputs[..i] {
            let both_stdout = is_stdio(pa) && is_stdio(pb);
            if both_stdout || (!is_stdio(pa) && !is_stdio(pb) && same_file(pa, pb)) {
                return Err(Error::PathConflict {
                    first: nb.to_string(),
                    second: na.to_string(),
                    path: pa.to_path_buf(),
                    msg: if both_stdout {
                        "both write to standard output".into()
                    } else {
                        "name the same output file".into()
                    },
                });
            }
        }
        for (nb, pb) in inputs {
            if !is_stdio(pa) && !is_stdio(pb) && same_file(pa, pb) {
                return Err(Error::PathConflict {
                    first: nb.to_string(),
                    second: na.to_string(),
                    path: pa.to_path_buf(),
                    msg: "the output would overwrite the input".into(),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "vorocosm-output-unit-{}-{name}",
            std::process::id()
        ));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn commit_renames_and_drop_removes() {
        let d = dir("commit");
        let p = d.join("a.txt");
        let mut f = AtomicFile::create(&p).unwrap();
        let tmp = f.temp_path().unwrap().to_path_buf();
        assert!(tmp.exists() && unfinished_paths().contains(&tmp));
        f.write_all(b"hello").unwrap();
        f.commit().unwrap();
        assert!(!tmp.exists() && !unfinished_paths().contains(&tmp));
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");

        let mut g = AtomicFile::create(&p).unwrap();
        let tmp = g.temp_path().unwrap().to_path_buf();
        g.write_all(b"partial").unwrap();
        drop(g);
        assert!(!tmp.exists() && !unfinished_paths().contains(&tmp));
        assert_eq!(std::fs::read(&p).unwrap(), b"hello", "old file kept");
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn missing_folder_names_the_path() {
        let e = AtomicFile::create("/nonexistent-vorocosm-dir/x.csv").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent-vorocosm-dir/x.csv: "),
            "{e}"
        );
    }
}
