//! Atomic outputs: commit renames, drop and errors remove the temporary file, the registry that
//! a signal handler empties, devices written in place, symlinks kept, path conflicts refused.

use std::io::Write;
use std::path::{Path, PathBuf};
use vorocosm::io::output::{
    check_paths, remove_unfinished, unfinished_paths, write_atomic, AtomicFile, Output,
};
use vorocosm::Error;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-io-output-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn temp_file_lives_beside_the_target_until_commit() {
    let d = dir("commit");
    let p = d.join("out.csv");
    let mut f = AtomicFile::create(&p).unwrap();
    let tmp = f.temp_path().unwrap().to_path_buf();
    assert_eq!(tmp.parent(), Some(d.as_path()));
    let tname = tmp.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        tname.starts_with(".out.") && tname.ends_with(".tmp.csv"),
        "{tname}"
    );
    f.write_all(&vec![b'a'; 1 << 20]).unwrap();
    assert!(!p.exists());
    f.commit().unwrap();
    assert_eq!(entries(&d), ["out.csv"]);
    assert_eq!(std::fs::metadata(&p).unwrap().len(), 1 << 20);
}

#[test]
fn path_taking_writers_go_through_the_temporary_path() {
    let d = dir("via");
    let p = d.join("fig.svg");
    vorocosm::io::output::write_via_path(&p, |tmp| {
        assert!(tmp.to_string_lossy().ends_with(".tmp.svg"));
        std::fs::write(tmp, "<svg/>").map_err(|e| Error::Io {
            path: tmp.to_path_buf(),
            source: e,
        })
    })
    .unwrap();
    assert_eq!(entries(&d), ["fig.svg"]);
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "<svg/>");
    let e = vorocosm::io::output::write_via_path(d.join("g.png"), |_| {
        Err(Error::param("plot", "failed"))
    });
    assert!(e.is_err());
    assert_eq!(entries(&d), ["fig.svg"]);
}

#[test]
fn drop_and_errors_leave_nothing() {
    let d = dir("drop");
    let p = d.join("out.csv");
    {
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"half a table").unwrap();
    }
    assert!(entries(&d).is_empty());
    let e = write_atomic(&p, |f| {
        f.write_all(b"rows").map_err(|e| f.io_error(e))?;
        Err(Error::param("test", "failed midway"))
    })
    .unwrap_err();
    assert!(e.to_string().contains("failed midway"));
    assert!(entries(&d).is_empty());
    // A panic while writing also removes it (drop runs during unwinding).
    let r = std::panic::catch_unwind(|| {
        let mut f = AtomicFile::create(d.join("p.csv")).unwrap();
        f.write_all(b"x").unwrap();
        panic!("boom");
    });
    assert!(r.is_err());
    assert!(entries(&d).is_empty());
}

#[test]
fn existing_file_is_replaced_whole_with_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let d = dir("replace");
    let p = d.join("t.csv");
    std::fs::write(&p, "old content").unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
    let mut f = AtomicFile::create(&p).unwrap();
    f.write_all(b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "old content");
    f.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

#[test]
fn a_symlink_is_followed_not_replaced() {
    let d = dir("link");
    let real = d.join("real.csv");
    std::fs::write(&real, "old").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let mut f = AtomicFile::create(&link).unwrap();
    f.write_all(b"new").unwrap();
    f.commit().unwrap();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
}

#[test]
fn devices_are_written_in_place() {
    let mut f = AtomicFile::create("/dev/null").unwrap();
    assert!(f.temp_path().is_none());
    f.write_all(b"discarded").unwrap();
    f.commit().unwrap();
    assert!(Path::new("/dev/null").exists());
    let mut f = AtomicFile::create("/dev/full").unwrap();
    let _ = f.write_all(&vec![0u8; 1 << 20]); // fails once the buffer spills
    let e = f.commit().unwrap_err().to_string();
    assert!(
        e.starts_with("/dev/full: ") && e.contains("No space left"),
        "{e}"
    );
}

#[test]
fn missing_folder_and_directory_targets_name_the_path() {
    let d = dir("bad");
    let e = AtomicFile::create(d.join("no/such/dir.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no/such/dir.csv") && !e.contains(".tmp"), "{e}");
    let e = AtomicFile::create(&d).unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
}

#[test]
fn remove_unfinished_clears_the_registry() {
    // The registry is process-wide and other tests run in parallel: check only our files.
    let d = dir("registry");
    let mut a = AtomicFile::create(d.join("a.csv")).unwrap();
    let b = AtomicFile::create(d.join("b.csv")).unwrap();
    a.write_all(b"x").unwrap();
    let ta = a.temp_path().unwrap().to_path_buf();
    let tb = b.temp_path().unwrap().to_path_buf();
    let reg = unfinished_paths();
    assert!(reg.contains(&ta) && reg.contains(&tb));
    assert!(remove_unfinished() >= 2);
    assert!(!ta.exists() && !tb.exists());
    assert!(!unfinished_paths().contains(&ta));
    // Committing after a cleanup is an error naming the file, never a stray file.
    let e = a.commit().unwrap_err().to_string();
    assert!(e.contains("a.csv"), "{e}");
    drop(b);
    assert!(entries(&d).is_empty());
}

#[test]
fn stdout_output_names_dash() {
    let o = Output::create("-").unwrap();
    assert!(o.is_stdout());
    assert_eq!(o.path(), Path::new("-"));
    o.commit().unwrap();
}

#[test]
fn conflicting_paths_are_refused() {
    let d = dir("conflict");
    let x = d.join("x.csv");
    let x2 = d.join(".").join("x.csv");
    let y = d.join("y.csv");
    let e = check_paths(&[("--out", &x), ("--faces", &x2)], &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--out and --faces name the same output file"),
        "{e}"
    );
    std::fs::write(&y, "seeds").unwrap();
    let hard = d.join("hard.csv");
    std::fs::hard_link(&y, &hard).unwrap();
    let e = check_paths(&[("--out", &hard)], &[("--seeds", &y)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("overwrite the input"), "{e}");
    let dash = Path::new("-");
    assert!(check_paths(&[("--out", dash), ("--faces", dash)], &[]).is_err());
    assert!(check_paths(&[("--out", dash)], &[("--seeds", dash)]).is_ok());
    let null = Path::new("/dev/null");
    assert!(check_paths(&[("--out", null), ("--faces", null)], &[]).is_ok());
    assert!(check_paths(&[("--out", &x), ("--faces", &y)], &[("--seeds", &hard)]).is_err());
    assert!(check_paths(&[("--out", &x)], &[("--seeds", &y)]).is_ok());
}
