//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/data/NAME` if the shared data set is present, else `None` (tests skip, saying so).
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let p = root().join("../shared/data").join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} is absent", p.display());
        None
    }
}

/// True if `tool` is on PATH. When it is not, the test is skipped with a message, unless
/// SIGNBOT_REQUIRE_TOOLS is set (the project's test script sets it), which makes it a failure.
pub fn have_tool(tool: &str, package: &str) -> bool {
    let found = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {tool}"))
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !found {
        if std::env::var_os("SIGNBOT_REQUIRE_TOOLS").is_some() {
            panic!("{tool} is required (Debian/PyPI package {package}); the README test command installs it");
        }
        eprintln!("skipping: {tool} not installed (package {package})");
    }
    found
}

/// True if `python` can run `import {modules}`. Skips or fails like [`have_tool`];
/// `package` names what to install.
pub fn have_python_modules(python: &str, modules: &str, package: &str) -> bool {
    let ok = Command::new(python)
        .args(["-c", &format!("import {modules}")])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        if std::env::var_os("SIGNBOT_REQUIRE_TOOLS").is_some() {
            panic!("{package} is required; the README test command installs it");
        }
        eprintln!("skipping: {package} not installed");
    }
    ok
}

/// Runs the signbot binary with `args`.
pub fn signbot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("signbot runs")
}

/// Runs signbot and returns stdout, failing the test with stderr if it exits non-zero.
pub fn signbot_ok(args: &[&str]) -> String {
    let out = signbot(args);
    assert!(
        out.status.success(),
        "signbot {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 output")
}

/// A scratch directory under target/ for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Path as &str.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}
