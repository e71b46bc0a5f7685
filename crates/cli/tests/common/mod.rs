//! What the binary's integration tests share: where the binary is, and the
//! one-line error contract (exit 1, one line on stderr naming the problem,
//! no panic).

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The `diagseq` binary under test.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diagseq"))
}

/// Runs the binary and checks a usage error: exit 2, no panic, stderr
/// containing each of `expect` (clap's own errors span several lines);
/// returns stderr.
pub fn usage_error(args: &[&str], expect: &[&str]) -> String {
    let out = Command::new(bin()).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for e in expect {
        assert!(err.contains(e), "{args:?}: {err:?} lacks {e:?}");
    }
    err
}

/// Runs the binary and checks the one-line, exit-1, no-panic contract, and
/// that stderr contains each of `expect`; returns stderr.
pub fn fails_cleanly(args: &[&str], expect: &[&str]) -> String {
    let out = Command::new(bin()).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{args:?}: {err:?} lacks {e:?}");
    }
    err
}
