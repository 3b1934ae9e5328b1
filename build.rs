//! Builds the ASL-LEX lexicon (`lexicon/asl-lex/<name>/sign.toml`, made by scripts/lexicon)
//! into the binary, as `policies/` is: a list of (name, file text) in `$OUT_DIR/lexicon.rs`.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("lexicon/asl-lex");
    println!("cargo::rerun-if-changed={}", dir.display());
    // Its parent too: a build that ran while the folder was missing (scripts/lexicon empties
    // it) must run again once it is back.
    println!(
        "cargo::rerun-if-changed={}",
        dir.parent().expect("a parent").display()
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .flatten()
                .filter(|e| e.path().join("sign.toml").is_file())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let mut out = String::from("&[\n");
    for n in &names {
        let file = dir.join(n).join("sign.toml");
        writeln!(
            out,
            "    ({n:?}, include_str!({:?})),",
            file.display().to_string()
        )
        .expect("writing to a String");
    }
    out.push_str("]\n");
    let target =
        Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("lexicon.rs");
    std::fs::write(target, out).expect("OUT_DIR is writable");
}
