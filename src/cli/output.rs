//! The command line's outputs: thin wrappers over [`vorocosm::io::output`] (the one
//! implementation of staged files and of their registry), plus what only the CLI needs:
//!
//! * **stdout** (`-` as an output path, the JSON of `--summary`): write errors name stdout; a
//!   closed stdout (the reader left, e.g. `| head`) is remembered ([`stdout_closed`]) and ends
//!   the program quietly with status 141 (128 + SIGPIPE, what a shell reports for a tool killed
//!   by SIGPIPE).
//! * **output folders** ([`StagedDir`], for `--out-dir`): written to a hidden staging folder
//!   beside the target and moved into place when the run completes; an existing folder keeps its
//!   other files. The io layer stages files only, so the folders have their own small registry,
//!   removed by [`remove_unfinished`] together with the io layer's files.
//!
//! [`remove_unfinished`] is what the signal handler and the panic hook call.

use anyhow::{bail, Context};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use vorocosm::io::output::AtomicFile;

/// Staging folders (and parent folders created for them) not yet committed.
static UNFINISHED_DIRS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static COUNTER: AtomicUsize = AtomicUsize::new(0);

fn lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock must not stop the clean-up.
    UNFINISHED_DIRS.lock().unwrap_or_else(|e| e.into_inner())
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

/// Removes every unfinished output: the io layer's staged files, then the staging folders
/// (newest first). Safe from a signal thread or a panic hook, and more than once.
pub fn remove_unfinished() {
    vorocosm::io::output::remove_unfinished();
    let mut g = lock();
    while let Some(p) = g.pop() {
        remove_path(&p);
    }
}

/// Whether a write to stdout failed because its reader closed it.
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::SeqCst)
}

/// Whether `e` (or a cause of it) is a closed pipe: remembered for the exit status.
pub fn note_broken_pipe(e: &anyhow::Error) -> bool {
    let hit = e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            || c.downcast_ref::<vorocosm::Error>()
                .is_some_and(vorocosm::Error::is_broken_pipe)
    });
    if hit {
        STDOUT_CLOSED.store(true, Ordering::SeqCst);
    }
    hit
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
    vorocosm::io::output::is_stdio(p)
}

/// The table format of an output path for [`vorocosm::io::table::TableWriter::create`]: the
/// `--format` given, else CSV for a path without an extension (a device such as `/dev/null`, a
/// FIFO, a bare name — as earlier versions wrote), else `None` (the writer decides by the
/// extension and refuses an unknown one).
pub fn table_format(
    path: &Path,
    explicit: Option<vorocosm::io::table::TableFormat>,
) -> Option<vorocosm::io::table::TableFormat> {
    explicit.or_else(|| {
        path.extension()
            .is_none()
            .then_some(vorocosm::io::table::TableFormat::Csv)
    })
}

/// Finishes several tables of one run ([`vorocosm::io::table::TableWriter`]): each is completed
/// first (pending rows, FITS row count, flush — so that a failing one is found before any is
/// committed), then each is committed.
///
/// # Errors
/// The first failing table (the tables not yet committed are removed).
pub fn finish_tables(tables: Vec<vorocosm::io::table::TableWriter>) -> anyhow::Result<()> {
    let mut tables = tables;
    for t in tables.iter_mut() {
        t.complete()?;
    }
    for t in tables {
        t.finish()?;
    }
    Ok(())
}

/// Writes an output through a function that takes a path (plotters, the mesh writers), staged
/// by [`vorocosm::io::output::write_via_path`]; `-` (stdout) is staged in the system's
/// temporary folder and copied to stdout.
///
/// # Errors
/// The writer's error, or the commit's.
pub fn write_via_path<F>(path: &Path, write: F) -> anyhow::Result<()>
where
    F: FnOnce(&Path) -> anyhow::Result<()>,
{
    if is_stdout(path) {
        let k = COUNTER.fetch_add(1, Ordering::SeqCst);
        let tmp_target =
            std::env::temp_dir().join(format!("vorocosm-stdout-{}-{k}", std::process::id()));
        // Staged like every file (removed on error or signal), never committed: copied out.
        let staged = AtomicFile::create(&tmp_target)?;
        let tmp = staged.temp_path().unwrap_or(staged.path()).to_path_buf();
        write(&tmp)?;
        let mut f = std::fs::File::open(&tmp)?;
        let mut out = Stdout;
        std::io::copy(&mut f, &mut out)?;
        out.flush()?;
        drop(staged);
        return Ok(());
    }
    let mut inner: Option<anyhow::Error> = None;
    let r = vorocosm::io::output::write_via_path(path, |p| {
        write(p).map_err(|e| {
            let msg = e.to_string();
            inner = Some(e);
            vorocosm::Error::Internal(msg)
        })
    });
    match (r, inner) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(e)) => Err(e),
        (Err(e), None) => Err(e.into()),
    }
}

fn staging_dir_name(target: &Path) -> anyhow::Result<PathBuf> {
    let name = target
        .file_name()
        .with_context(|| format!("{}: not a folder name", target.display()))?
        .to_string_lossy()
        .into_owned();
    let k = COUNTER.fetch_add(1, Ordering::SeqCst);
    let tmp = format!(".{name}.vorocosm-tmpdir{}-{k}", std::process::id());
    Ok(match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    })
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
        let parent = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut created_parent = None;
        if !parent.exists() {
            // The topmost missing ancestor, removed if the run fails.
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
        let tmp = staging_dir_name(path)?;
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
        // Hold the registry while moving so that a signal cannot remove half of it.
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

/// Refuses an output path given twice and an output that is also an input
/// ([`vorocosm::io::output::check_paths`]).
///
/// # Errors
/// One line naming both options.
pub fn check_distinct(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    vorocosm::io::output::check_paths(outputs, inputs)?;
    Ok(())
}

/// The output checks of a command that reads `--seeds` and writes the optional files `files`
/// (flag, path) and/or a `--summary` on stdout: at least one output ("nothing to write: give
/// `hint`"), and all of them distinct from each other and from the seed file.
///
/// # Errors
/// One line: nothing to write, or the two options naming the same file.
pub fn check_run_outputs(
    files: &[(&str, Option<&Path>)],
    summary: bool,
    seeds: Option<&Path>,
    hint: &str,
) -> anyhow::Result<()> {
    let mut outs: Vec<(&str, &Path)> = files
        .iter()
        .filter_map(|(flag, p)| p.map(|p| (*flag, p)))
        .collect();
    if summary {
        outs.push(("--summary", Path::new("-")));
    }
    if outs.is_empty() {
        anyhow::bail!("nothing to write: give {hint}");
    }
    let ins: Vec<(&str, &Path)> = seeds.map(|p| ("--seeds", p)).into_iter().collect();
    check_distinct(&outs, &ins)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registries are process-wide: these tests must not clean up each other's files.
    static SERIAL: Mutex<()> = Mutex::new(());

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("vorocosm-out-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn tables_appear_only_when_all_are_finished() {
        use vorocosm::io::table::{Column, Dtype, Metadata, TableWriter};
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("commit");
        let (p, q) = (d.join("a.csv"), d.join("b.fits"));
        let cols = [Column::new("x", Dtype::F64)];
        let meta = Metadata::default();
        let mut a = TableWriter::create(&p, None, &cols, &meta).unwrap();
        let mut b = TableWriter::create(&q, None, &cols, &meta).unwrap();
        a.row().unwrap().f64(1.0).end_row();
        b.row().unwrap().f64(2.0).end_row();
        assert!(!p.exists() && !q.exists());
        finish_tables(vec![a, b]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n1\n");
        assert!(std::fs::read(&q).unwrap().starts_with(b"SIMPLE"));
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            2,
            "staging files renamed"
        );
        // A table dropped unfinished (an error) leaves the old file and no staging file.
        let mut a = TableWriter::create(&p, None, &cols, &meta).unwrap();
        a.row().unwrap().f64(5.0).end_row();
        drop(a);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n1\n");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
    }

    #[test]
    fn remove_unfinished_removes_staged_folders() {
        let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let d = dir("registry");
        let s = StagedDir::new(&d.join("run")).unwrap();
        std::fs::write(s.path().join("t.csv"), b"half").unwrap();
        remove_unfinished();
        assert!(!s.path().exists());
        drop(s);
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
}
