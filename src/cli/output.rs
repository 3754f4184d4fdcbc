//! Every file the CLI writes, and stdout.
//!
//! * **Staged outputs.** A file is written to a hidden temporary file in the same folder
//!   (`.NAME.vorocosm-tmpPID.EXT`, the extension kept for writers that choose a format from
//!   it) and renamed over its final name only when complete ([`Staged::commit`]); a folder of
//!   outputs is written to a hidden temporary folder and moved into place at the end
//!   ([`StagedDir`]). Every staging path is registered *before* it is created, so an error, a
//!   panic, SIGINT, SIGTERM or SIGHUP removes what was not finished ([`remove_unfinished`]):
//!   no output is ever left half-written under its final name. An output that exists and is
//!   not a regular file (`/dev/null`, `/dev/full`, a FIFO) is written in place, never replaced.
//! * **Distinct paths.** The same path given to two outputs, or an output that is also an input,
//!   is refused before anything is computed ([`check_distinct`]).
//! * **stdout** (`-` as an output path, and the JSON of `--summary`): write errors are errors
//!   naming stdout; a closed stdout (the reader left, e.g. `| head`) is remembered
//!   ([`stdout_closed`]) and ends the program quietly with status 141 (128 + SIGPIPE, what a
//!   shell reports for a tool killed by SIGPIPE).
//!
//! When `vorocosm::io::output` (the io-formats branch) lands, its registry of unfinished files
//! is removed by the same [`remove_unfinished`].

use anyhow::{bail, Context};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// Staging paths (files and folders) not yet committed, plus folders created for them.
static UNFINISHED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static COUNTER: AtomicUsize = AtomicUsize::new(0);

fn lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock must not stop the clean-up.
    UNFINISHED.lock().unwrap_or_else(|e| e.into_inner())
}

fn register(p: &Path) {
    lock().push(p.to_path_buf());
}

fn unregister(p: &Path) {
    let mut g = lock();
    if let Some(i) = g.iter().rposition(|q| q == p) {
        g.remove(i);
    }
}

fn remove_path(p: &Path) {
    match std::fs::symlink_metadata(p) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(p);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(p);
        }
        Err(_) => {}
    }
}

/// Removes every registered unfinished output (newest first). Safe to call from a signal
/// thread or a panic hook, and more than once.
pub fn remove_unfinished() {
    let mut g = lock();
    while let Some(p) = g.pop() {
        remove_path(&p);
    }
}

/// Whether a write to stdout failed because its reader closed it.
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::SeqCst)
}

fn stdout_error(e: std::io::Error) -> std::io::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        STDOUT_CLOSED.store(true, Ordering::SeqCst);
    }
    std::io::Error::new(e.kind(), format!("writing to stdout: {e}"))
}

/// stdout as a writer whose errors name stdout and record a closed pipe.
#[derive(Debug, Default)]
pub struct Stdout;

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        std::io::stdout().lock().write(buf).map_err(stdout_error)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        std::io::stdout()
            .lock()
            .write_all(buf)
            .map_err(stdout_error)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stdout().lock().flush().map_err(stdout_error)
    }
}

/// Prints `text` (a newline is added) on stdout.
///
/// # Errors
/// A failed write (closed pipe, full disk).
pub fn print_text(text: &str) -> anyhow::Result<()> {
    let mut s = Stdout;
    s.write_all(text.as_bytes())?;
    s.write_all(b"\n")?;
    s.flush()?;
    Ok(())
}

/// Prints a value as pretty JSON on stdout.
///
/// # Errors
/// A failed write (closed pipe, full disk).
pub fn print_json<T: serde::Serialize + ?Sized>(v: &T) -> anyhow::Result<()> {
    print_text(&serde_json::to_string_pretty(v)?)
}

/// Whether `p` means stdout.
pub fn is_stdout(p: &Path) -> bool {
    p.as_os_str() == "-"
}

/// An output file written to a staging path and renamed into place by [`Staged::commit`];
/// dropped uncommitted, the staging file is removed.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    /// `None`: written in place (a device or FIFO).
    tmp: Option<PathBuf>,
    done: bool,
}

fn staging_name(target: &Path, tag: &str) -> anyhow::Result<PathBuf> {
    let name = target
        .file_name()
        .with_context(|| format!("{}: not a file name", target.display()))?;
    let name = name.to_string_lossy();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s.to_string(), format!(".{e}")),
        _ => (name.to_string(), String::new()),
    };
    let k = COUNTER.fetch_add(1, Ordering::SeqCst);
    let tmp = format!(".{stem}.vorocosm-{tag}{}-{k}{ext}", std::process::id());
    Ok(match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    })
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

impl Staged {
    /// Prepares the output `path` (nothing is created yet: the caller writes to
    /// [`Staged::path`]).
    ///
    /// # Errors
    /// `path` is a folder, or its folder does not exist.
    pub fn new(path: &Path) -> anyhow::Result<Staged> {
        if is_stdout(path) {
            bail!("internal: stdout has no staging file");
        }
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => bail!("{}: is a folder, not a file", path.display()),
            Ok(m) if !m.is_file() => {
                return Ok(Staged {
                    target: path.to_path_buf(),
                    tmp: None,
                    done: false,
                })
            }
            _ => {}
        }
        let dir = parent_of(path);
        if !dir.is_dir() {
            bail!(
                "{}: the folder {} does not exist",
                path.display(),
                dir.display()
            );
        }
        let tmp = staging_name(path, "tmp")?;
        register(&tmp);
        Ok(Staged {
            target: path.to_path_buf(),
            tmp: Some(tmp),
            done: false,
        })
    }

    /// Where to write now.
    pub fn path(&self) -> &Path {
        self.tmp.as_deref().unwrap_or(&self.target)
    }

    /// Renames the finished file over its final name.
    ///
    /// # Errors
    /// The rename fails.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.done = true;
        if let Some(tmp) = &self.tmp {
            // Hold the registry while renaming so that a signal cannot remove half of it.
            let mut g = lock();
            let r = std::fs::rename(tmp, &self.target);
            if let Some(i) = g.iter().rposition(|q| q == tmp) {
                g.remove(i);
            }
            drop(g);
            if let Err(e) = r {
                remove_path(tmp);
                return Err(e).with_context(|| format!("renaming into {}", self.target.display()));
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            if let Some(tmp) = &self.tmp {
                remove_path(tmp);
                unregister(tmp);
            }
        }
    }
}

enum Sink {
    Stdout(std::io::BufWriter<Stdout>),
    File(std::io::BufWriter<std::fs::File>, Staged),
}

/// A buffered output file (or stdout for `-`) whose write errors name it; call
/// [`OutFile::finish`] when complete.
pub struct OutFile {
    sink: Sink,
    name: String,
}

impl OutFile {
    /// Creates the output `path` (`-` = stdout), staged.
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create(path: &Path) -> anyhow::Result<OutFile> {
        if is_stdout(path) {
            return Ok(OutFile {
                sink: Sink::Stdout(std::io::BufWriter::with_capacity(1 << 16, Stdout)),
                name: "stdout".into(),
            });
        }
        let st = Staged::new(path)?;
        let f = std::fs::File::create(st.path())
            .with_context(|| format!("creating {}", path.display()))?;
        Ok(OutFile {
            sink: Sink::File(std::io::BufWriter::with_capacity(1 << 16, f), st),
            name: path.display().to_string(),
        })
    }

    fn err(&self, e: std::io::Error) -> std::io::Error {
        match self.sink {
            Sink::Stdout(_) => e, // already names stdout
            Sink::File(..) => std::io::Error::new(e.kind(), format!("writing {}: {e}", self.name)),
        }
    }

    /// Flushes and commits the output.
    ///
    /// # Errors
    /// The last writes or the rename fail.
    pub fn finish(self) -> anyhow::Result<()> {
        let name = self.name;
        match self.sink {
            Sink::Stdout(mut w) => w.flush()?,
            Sink::File(w, st) => {
                let f = w
                    .into_inner()
                    .map_err(|e| e.into_error())
                    .with_context(|| format!("writing {name}"))?;
                if st.tmp.is_some() {
                    // Durable before the rename: a crash never leaves an empty file under the
                    // final name.
                    f.sync_all().with_context(|| format!("writing {name}"))?;
                }
                drop(f);
                st.commit()?;
            }
        }
        Ok(())
    }
}

impl Write for OutFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = match &mut self.sink {
            Sink::Stdout(w) => w.write(buf),
            Sink::File(w, _) => w.write(buf),
        };
        r.map_err(|e| self.err(e))
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        let r = match &mut self.sink {
            Sink::Stdout(w) => w.write_all(buf),
            Sink::File(w, _) => w.write_all(buf),
        };
        r.map_err(|e| self.err(e))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let r = match &mut self.sink {
            Sink::Stdout(w) => w.flush(),
            Sink::File(w, _) => w.flush(),
        };
        r.map_err(|e| self.err(e))
    }
}

/// Writes an output through a function that takes a path (plotters, the mesh writers): the
/// function writes the staging path, which is committed when it succeeds; `-` (stdout) is
/// staged in the system's temporary folder and copied to stdout.
///
/// # Errors
/// The writer's error, or the commit's.
pub fn write_via_path<F>(path: &Path, write: F) -> anyhow::Result<()>
where
    F: FnOnce(&Path) -> anyhow::Result<()>,
{
    if is_stdout(path) {
        let tmp = staging_name(&std::env::temp_dir().join("stdout"), "stdout")?;
        register(&tmp);
        let r = (|| -> anyhow::Result<()> {
            write(&tmp)?;
            let mut f = std::fs::File::open(&tmp)?;
            let mut out = Stdout;
            std::io::copy(&mut f, &mut out)?;
            out.flush()?;
            Ok(())
        })();
        remove_path(&tmp);
        unregister(&tmp);
        return r;
    }
    let st = Staged::new(path)?;
    write(st.path())?;
    st.commit()
}

/// An output folder written to a hidden staging folder beside it and moved into place by
/// [`StagedDir::commit`]: an existing folder keeps its other files and gets the new ones only
/// when the run completes; a failed run leaves no folder behind (parents it created included).
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    tmp: PathBuf,
    created_parent: Option<PathBuf>,
    done: bool,
}

impl StagedDir {
    /// Prepares the output folder `path` (its missing parents are created and removed again on
    /// failure).
    ///
    /// # Errors
    /// `path` exists and is not a folder, or the folders cannot be created.
    pub fn new(path: &Path) -> anyhow::Result<StagedDir> {
        if is_stdout(path) {
            bail!("an output folder cannot be stdout");
        }
        if let Ok(m) = std::fs::metadata(path) {
            if !m.is_dir() {
                bail!("{}: exists and is not a folder", path.display());
            }
        }
        let parent = parent_of(path);
        // The topmost missing ancestor, removed if the run fails.
        let mut created_parent = None;
        if !parent.exists() {
            let mut top = parent.clone();
            while let Some(p) = top.parent() {
                if p.as_os_str().is_empty() || p.exists() {
                    break;
                }
                top = p.to_path_buf();
            }
            register(&top);
            std::fs::create_dir_all(&parent)
                .with_context(|| format!("creating {}", parent.display()))?;
            created_parent = Some(top);
        }
        let tmp = staging_name(path, "tmpdir")?;
        register(&tmp);
        std::fs::create_dir(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(StagedDir {
            target: path.to_path_buf(),
            tmp,
            created_parent,
            done: false,
        })
    }

    /// Where to write now.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Moves the staged files into the final folder.
    ///
    /// # Errors
    /// A rename fails.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.done = true;
        let g = lock();
        let r = if self.target.exists() {
            merge_into(&self.tmp, &self.target)
        } else {
            std::fs::rename(&self.tmp, &self.target).map_err(anyhow::Error::from)
        };
        drop(g);
        unregister(&self.tmp);
        if let Some(p) = &self.created_parent {
            unregister(p);
        }
        remove_path(&self.tmp);
        r.with_context(|| format!("moving the outputs into {}", self.target.display()))
    }
}

fn merge_into(src: &Path, dst: &Path) -> anyhow::Result<()> {
    for e in std::fs::read_dir(src)? {
        let e = e?;
        let to = dst.join(e.file_name());
        if e.file_type()?.is_dir() && to.is_dir() {
            merge_into(&e.path(), &to)?;
        } else {
            if to.is_dir() {
                std::fs::remove_dir_all(&to)?;
            }
            std::fs::rename(e.path(), &to)?;
        }
    }
    Ok(())
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.done {
            remove_path(&self.tmp);
            unregister(&self.tmp);
            if let Some(p) = &self.created_parent {
                remove_path(p);
                unregister(p);
            }
        }
    }
}

#[derive(PartialEq)]
enum Identity {
    Stdout,
    Inode(u64, u64),
    Path(PathBuf),
    /// A device or FIFO: may appear more than once (e.g. two outputs to /dev/null).
    Special,
}

fn identity(p: &Path) -> Identity {
    use std::os::unix::fs::MetadataExt;
    if is_stdout(p) {
        return Identity::Stdout;
    }
    if let Ok(m) = std::fs::metadata(p) {
        if !m.is_file() && !m.is_dir() {
            return Identity::Special;
        }
        return Identity::Inode(m.dev(), m.ino());
    }
    let name = p.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    let dir = parent_of(p);
    let dir = std::fs::canonicalize(&dir).unwrap_or_else(|_| {
        std::env::current_dir()
            .map(|c| c.join(&dir))
            .unwrap_or(dir.clone())
    });
    Identity::Path(dir.join(name))
}

/// Refuses an output path given twice and an output that is also an input (compared by file
/// identity for existing files, by canonical folder and name for new ones).
///
/// # Errors
/// One line naming both options.
pub fn check_distinct(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let ids: Vec<Identity> = outputs.iter().map(|(_, p)| identity(p)).collect();
    for i in 0..outputs.len() {
        if ids[i] == Identity::Special {
            continue;
        }
        for j in 0..i {
            if ids[i] == ids[j] {
                bail!(
                    "{} and {} are the same output ({}): give each output its own file",
                    outputs[j].0,
                    outputs[i].0,
                    outputs[i].1.display()
                );
            }
        }
        for (flag, p) in inputs {
            if identity(p) == ids[i] {
                bail!(
                    "{} {} is also the input {flag}: the output would destroy it",
                    outputs[i].0,
                    outputs[i].1.display()
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry is process-wide: these tests must not clean up each other's files.
    static SERIAL: Mutex<()> = Mutex::new(());

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("vorocosm-out-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_staged_file_appears_only_on_commit() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("commit");
        let p = d.join("a.csv");
        let mut f = OutFile::create(&p).unwrap();
        f.write_all(b"x\n1\n").unwrap();
        assert!(!p.exists());
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "one staging file"
        );
        f.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n1\n");
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "staging file renamed"
        );
        // Dropped uncommitted: nothing is left, and the old file is untouched.
        let mut f = OutFile::create(&p).unwrap();
        f.write_all(b"partial").unwrap();
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n1\n");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
    }

    #[test]
    fn remove_unfinished_removes_registered_staging_files() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("registry");
        let st = Staged::new(&d.join("b.vtu")).unwrap();
        assert!(
            st.path().to_string_lossy().ends_with(".vtu"),
            "extension kept"
        );
        std::fs::write(st.path(), b"half").unwrap();
        remove_unfinished();
        assert!(!st.path().exists());
        drop(st);
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
    }

    #[test]
    fn a_staged_folder_merges_into_an_existing_one_and_leaves_nothing_on_failure() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("folder");
        let out = d.join("new/deeper/run");
        let s = StagedDir::new(&out).unwrap();
        std::fs::write(s.path().join("t.csv"), b"1").unwrap();
        drop(s);
        assert!(
            !d.join("new").exists(),
            "created parents removed on failure"
        );
        let s = StagedDir::new(&out).unwrap();
        std::fs::create_dir(s.path().join("sub")).unwrap();
        std::fs::write(s.path().join("sub/t.csv"), b"1").unwrap();
        s.commit().unwrap();
        std::fs::write(out.join("keep.txt"), b"k").unwrap();
        let s = StagedDir::new(&out).unwrap();
        std::fs::create_dir(s.path().join("sub")).unwrap();
        std::fs::write(s.path().join("sub/t.csv"), b"2").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read_to_string(out.join("sub/t.csv")).unwrap(), "2");
        assert_eq!(std::fs::read_to_string(out.join("keep.txt")).unwrap(), "k");
        assert_eq!(std::fs::read_dir(out.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn duplicate_outputs_and_output_equal_input_are_refused() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("distinct");
        let a = d.join("a.csv");
        let a2 = d.join(".").join("a.csv");
        assert!(check_distinct(&[("--out", &a), ("--faces", &a2)], &[]).is_err());
        std::fs::write(&a, b"x").unwrap();
        assert!(check_distinct(&[("--out", &a2)], &[("--seeds", &a)]).is_err());
        let b = d.join("b.csv");
        assert!(check_distinct(&[("--out", &a), ("--faces", &b)], &[]).is_ok());
        let null = Path::new("/dev/null");
        assert!(check_distinct(&[("--out", null), ("--faces", null)], &[]).is_ok());
        let dash = Path::new("-");
        assert!(check_distinct(&[("--out", dash), ("--faces", dash)], &[]).is_err());
    }

    #[test]
    fn devices_are_written_in_place() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let st = Staged::new(Path::new("/dev/null")).unwrap();
        assert_eq!(st.path(), Path::new("/dev/null"));
        st.commit().unwrap();
        assert!(Path::new("/dev/null").exists());
    }
}
