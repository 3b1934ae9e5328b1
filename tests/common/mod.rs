//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod dds;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Skips the calling test, saying `why`. Where a skip would hide a missing part, it fails
/// instead: under SIGNBOT_REQUIRE_TOOLS (the project's test script sets it unless told
/// SIGNBOT_ALLOW_SKIPS) this panics. Otherwise the skip is printed and, when
/// SIGNBOT_SKIP_LOG names a file, appended to it with the test's name, so the test script
/// can count what a plain "ok" would hide.
pub fn skip(why: &str) {
    if std::env::var_os("SIGNBOT_REQUIRE_TOOLS").is_some() {
        panic!("{why}: nothing may be skipped under SIGNBOT_REQUIRE_TOOLS (set SIGNBOT_ALLOW_SKIPS=1 for ./scripts/test to skip and count)");
    }
    eprintln!("skipping: {why}");
    if let Some(log) = std::env::var_os("SIGNBOT_SKIP_LOG") {
        use std::io::Write;
        let test = std::thread::current()
            .name()
            .unwrap_or("(unnamed)")
            .to_owned();
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log)
            .unwrap_or_else(|e| panic!("SIGNBOT_SKIP_LOG {}: {e}", Path::new(&log).display()));
        // One line per skip, written whole, so parallel tests do not interleave.
        f.write_all(format!("{} {test}: {why}\n", env!("CARGO_CRATE_NAME")).as_bytes())
            .unwrap();
    }
}

/// `../shared/data/NAME` if the shared data set is present, else `None` (the test skips
/// through [`skip`]: a failure under SIGNBOT_REQUIRE_TOOLS).
pub fn shared_data(name: &str) -> Option<PathBuf> {
    let p = root().join("../shared/data").join(name);
    if p.exists() {
        Some(p)
    } else {
        skip(&format!("{} is absent", p.display()));
        None
    }
}

/// True if `tool` is on PATH. When it is not, the test skips through [`skip`] (a failure
/// under SIGNBOT_REQUIRE_TOOLS).
pub fn have_tool(tool: &str, package: &str) -> bool {
    let found = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {tool}"))
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !found {
        skip(&format!(
            "{tool} is not installed (Debian/PyPI package {package}; the README test command installs it)"
        ));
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
        skip(&format!(
            "{package} is not installed (the README test command installs it)"
        ));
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

/// Trains GR1T2's policy for FATHER briefly (8,192 samples, a few seconds) into `out`: a
/// robot's policy for tests, since none ships.
pub fn train_gr1t2_father(out: &Path) {
    signbot_ok(&[
        "--body",
        "gr1t2",
        "train",
        "--sign",
        "father",
        "--timesteps",
        "8192",
        "--out",
        s(out),
        "--quiet",
    ]);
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

/// Runs `python3` with `args` (a script and its arguments, or `-c CODE`), failing the test
/// with its stderr if it exits non-zero; returns stdout.
pub fn python(args: &[&std::ffi::OsStr]) -> Vec<u8> {
    let out = Command::new("python3")
        .args(args)
        .current_dir(root())
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "python3 {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Runs the fixture `tests/fixtures/SCRIPT` with `args` and parses what it prints as JSON.
pub fn fixture_json(script: &str, args: &[&str]) -> serde_json::Value {
    let script = root().join("tests/fixtures").join(script);
    let mut all = vec![script.as_os_str()];
    all.extend(args.iter().map(std::ffi::OsStr::new));
    serde_json::from_slice(&python(&all)).expect("the fixture prints JSON")
}

/// Runs signbot with `args` (which should ask for `--json`) and parses its output.
pub fn signbot_json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&signbot_ok(args)).expect("signbot prints JSON")
}

/// The retargeting evaluation of a motion file, as `signbot evaluate --json` prints it.
pub fn retarget_motion(path: &Path) -> serde_json::Value {
    signbot_json(&[
        "evaluate",
        "--motion",
        s(path),
        "--controller",
        "retarget",
        "--json",
    ])
}

/// The files with extension `ext` one folder below `root` (`folder/name.ext`), relative to
/// it, sorted.
pub fn files_one_below(root: &Path, ext: &str) -> Vec<String> {
    let mut found = Vec::new();
    for folder in std::fs::read_dir(root).unwrap() {
        let folder = folder.unwrap().path();
        for f in std::fs::read_dir(&folder).into_iter().flatten() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == ext) {
                found.push(f.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
    found.sort();
    found
}
