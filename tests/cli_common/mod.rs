//! Helpers shared by the command-line tests (`mod cli_common;` in each `tests/cli_*.rs`).
#![allow(dead_code)] // each test crate uses a subset

use std::path::PathBuf;
use std::process::Command;

/// The `vorocosm` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vorocosm"))
}

/// A path for `name` in a temporary directory of this test crate and process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "vorocosm-{}-{}",
        env!("CARGO_CRATE_NAME").replace('_', "-"),
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Runs `vorocosm args…`, asserts success and parses stdout as JSON.
pub fn run_json(args: &[&str]) -> serde_json::Value {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Asserts that `vorocosm args…` exits with 2 and one stderr line containing `needle`.
pub fn fails(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?} should exit 2");
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
    assert!(e.contains(needle), "{args:?}: '{e}' lacks '{needle}'");
}
