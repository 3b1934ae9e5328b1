//! The ASL-LEX lexicon: every entry of ASL-LEX 2.0 goes through the compiler, the shipped
//! 300 are what it makes, every body compiles them, and words name them.

mod common;

use common::{s, scratch, shared_data, signbot, signbot_ok};
use signbot::model::Model;
use signbot::motion::asllex;
use signbot::motion::library::{self, Index, LEXICON};
use signbot::motion::sign::Sign;
use std::collections::BTreeSet;
use std::path::Path;

/// The entries signbot's arm cannot reach as the compiler places them (each stays more than
/// 1 cm from a target): three put a hand point on the other hand's fingertips. None is among
/// the 300 shipped.
const OUT_OF_SIGNBOTS_REACH: [&str; 3] = ["junior", "next", "priority"];

#[test]
fn every_asl_lex_entry_compiles_into_a_sign_file_and_nearly_all_onto_signbot() {
    let Some(dir) = shared_data("asl-lex") else {
        return;
    };
    let entries = asllex::read(&dir.join("signs.csv")).unwrap();
    assert_eq!(entries.len(), 2723);
    let model = Model::signbot();
    let mut unreachable = BTreeSet::new();
    let mut names = BTreeSet::new();
    for e in &entries {
        let c = asllex::compile(e).unwrap_or_else(|err| panic!("{err}"));
        assert!(library::valid_name(&c.name), "{}", c.name);
        assert!(names.insert(c.name.clone()), "two entries named {}", c.name);
        let sign = Sign::from_toml(&c.toml, &c.name).unwrap();
        let a = sign.asl_lex.as_ref().unwrap();
        assert_eq!(a.entry, e.id());
        assert_eq!(a.morpheme.len(), e.morphemes());
        assert!(
            !a.chosen.is_empty(),
            "{}: nothing said about what was chosen",
            c.name
        );
        if let Err(err) = sign.compile(&model, &c.name) {
            assert!(
                err.to_string().contains("cannot reach"),
                "{}: {err}",
                c.name
            );
            unreachable.insert(c.name);
        }
    }
    // ASL-LEX has four IDs twice (bite, drag, take_off, type): the later ones get `-2`.
    for n in ["bite-2", "drag-2", "take_off-2", "type-2"] {
        assert!(names.contains(n), "{n}");
    }
    assert_eq!(
        unreachable.iter().map(String::as_str).collect::<Vec<_>>(),
        OUT_OF_SIGNBOTS_REACH,
        "the entries out of signbot's reach changed"
    );
}

#[test]
fn the_shipped_lexicon_is_what_the_compiler_makes_of_the_300_most_frequent() {
    let Some(dir) = shared_data("asl-lex") else {
        return;
    };
    let entries = asllex::read(&dir.join("signs.csv")).unwrap();
    let top = asllex::select(&entries, Some(300), None);
    let folder = common::root().join("lexicon/asl-lex");
    let mut want = BTreeSet::new();
    for e in &top {
        let c = asllex::compile(e).unwrap();
        let shipped = std::fs::read_to_string(folder.join(&c.name).join("sign.toml"))
            .unwrap_or_else(|err| panic!("{}: {err} (run scripts/lexicon)", c.name));
        assert!(
            shipped == c.toml,
            "lexicon/asl-lex/{}/sign.toml is not what the compiler makes: run scripts/lexicon",
            c.name
        );
        want.insert(c.name);
    }
    let shipped: BTreeSet<String> = LEXICON.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(
        shipped, want,
        "the built-in lexicon is not the 300 most frequent"
    );
    let notice = std::fs::read_to_string(folder.join("NOTICE.md")).unwrap();
    assert!(
        notice.contains("CC BY-NC 4.0") && notice.contains("Sehyr"),
        "{notice}"
    );
}

#[test]
fn every_lexicon_sign_compiles_on_every_body() {
    for body in ["signbot", "gr1t2", "g1"] {
        let model = Model::body(body).unwrap();
        let mut failed = Vec::new();
        let mut cannot_form = BTreeSet::new();
        let mut at_limit = BTreeSet::new();
        for (name, text) in LEXICON {
            let sign = Sign::from_toml(text, name).unwrap();
            match sign.compile(&model, name) {
                Ok((clip, report)) => {
                    assert!(clip.matches(&model), "{body} {name}");
                    for h in &report.hands {
                        cannot_form.extend(h.cannot_form.iter().cloned());
                        if !h.at_limit.is_empty() {
                            at_limit.insert(*name);
                        }
                    }
                }
                Err(e) => failed.push(format!("{name}: {e}")),
            }
        }
        let names: Vec<&str> = failed
            .iter()
            .map(|f| f.split(':').next().unwrap())
            .collect();
        assert!(names.is_empty(), "{body}: {failed:#?}");
        // Key poses keep 3° inside the arm's limits (limit_margin_deg): 145 signs pressed a
        // joint to a limit on signbot without the margin; RESPONSIBILITY, the last, reached
        // the top of its own shoulder with the palm only there, and now uses the fingertips.
        if body == "signbot" {
            assert_eq!(at_limit.into_iter().collect::<Vec<_>>(), Vec::<&str>::new());
        }
        // G1's Dex3 hand has no ring or little finger: the shapes that extend them are
        // reported, never faked.
        if body == "g1" {
            assert_eq!(
                cannot_form.into_iter().collect::<Vec<_>>(),
                ["little", "ring"],
                "{body}"
            );
        } else {
            assert!(cannot_form.is_empty(), "{body}: {cannot_form:?}");
        }
    }
}

#[test]
fn words_glosses_entry_ids_and_translations_name_signs() {
    let index = Index::of(Path::new("/nonexistent"));
    for (word, sign) in [
        ("thank_you", "thank_you"),
        ("THANK-YOU", "thank_you"),
        ("thank you", "thank_you"),
        ("Thanks", "thank_you"),
        ("this/it", "this_it"),
        ("I_love_you", "i_love_you"),
        ("HELLO", "hello"),
        ("fs-a", "fs-a"),
        ("MOTHER", "mother"),
        // The hand-written MOTHER and YES answer to the lexicon's translations of theirs.
        ("mom", "mother"),
        ("yep", "yes"),
    ] {
        assert_eq!(index.resolve(word).unwrap(), sign, "{word}");
    }
    let e = index.resolve("eat").unwrap_err().to_string();
    assert!(
        e.contains("`eat` could be") && e.contains("`eat_1` (") && e.contains("`eat_2` ("),
        "{e}"
    );
    let e = index.resolve("thank yuo").unwrap_err().to_string();
    assert!(
        e.contains("no sign `thank yuo`") && e.contains("did you mean") && e.contains("thank_you"),
        "{e}"
    );
    let e = index.resolve("../etc/passwd").unwrap_err().to_string();
    assert!(e.contains("is not a sign name"), "{e}");
    // The hand-written MOTHER overrides ASL-LEX's.
    let mother = library::source(Path::new("/nonexistent"), "mother").unwrap();
    assert_eq!(mother.origin, "built-in policies/mother/sign.toml");
    assert!(LEXICON.iter().any(|(n, _)| *n == "mother"));
    let listed = library::list(Path::new("/nonexistent"));
    assert!(listed
        .iter()
        .any(|(n, from)| n == "mother" && from == "built in"));
    assert!(listed
        .iter()
        .any(|(n, from)| n == "water" && from == "built in (ASL-LEX)"));
}

#[test]
fn a_sentence_of_lexicon_signs_and_a_spelled_name_plays() {
    let out = signbot_ok(&["perform", "HELLO", "MY", "NAME", "J-O-H-N", "thank you"]);
    assert!(
        out.contains("performed hello my name fs-j fs-o fs-h fs-n thank_you"),
        "{out}"
    );
    let out = signbot(&["perform", "eat"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("`eat` could be"),
        "{err}"
    );
}

#[test]
fn import_writes_a_lexicon_the_signs_option_finds() {
    let Some(dir) = shared_data("asl-lex") else {
        return;
    };
    let out = scratch("lexicon-import");
    let csv = dir.join("signs.csv");
    let text = signbot_ok(&["import", "asl-lex", s(&csv), "-o", s(&out), "--top", "5"]);
    assert!(
        text.contains("5 of 2723 entries") && text.contains("5 compile on signbot"),
        "{text}"
    );
    let folders: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("sign.toml").is_file())
        .collect();
    assert_eq!(folders.len(), 5);
    assert!(out.join("NOTICE.md").is_file());
    let listed = signbot_ok(&["sign", "list", "--signs", s(&out)]);
    assert!(
        listed.contains("water") && listed.contains(s(&out)),
        "{listed}"
    );
    // A frequency floor instead of a count.
    let high = scratch("lexicon-import-high");
    let text = signbot_ok(&[
        "import",
        "asl-lex",
        s(&csv),
        "-o",
        s(&high),
        "--min-frequency",
        "6.8",
    ]);
    assert!(text.contains(" of 2723 entries"), "{text}");
    let n = std::fs::read_dir(&high)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .count();
    let rated = asllex::read(&csv)
        .unwrap()
        .iter()
        .filter(|e| e.frequency().is_some_and(|f| f >= 6.8))
        .count();
    assert_eq!(n, rated);
    assert!(n > 0 && n < 20, "{n}");
}

/// Agreement per parameter, in %, of every sign with ASL-LEX codes performed on `body`.
fn agreement(body: &str) -> std::collections::BTreeMap<&'static str, f64> {
    use signbot::imitation::phonology;
    let model = std::sync::Arc::new(Model::body(body).unwrap());
    let config = signbot::config::Config::default();
    let mut counts: std::collections::BTreeMap<&'static str, (usize, usize)> = Default::default();
    for (name, text) in LEXICON {
        let sign = Sign::from_toml(text, name).unwrap();
        let Ok((clip, _)) = sign.compile(&model, name) else {
            continue;
        };
        let checked = phonology::check(&model, &config, &clip, sign.asl_lex.as_ref().unwrap())
            .unwrap_or_else(|e| panic!("{body} {name}: {e}"));
        for a in &checked.agreements {
            if let Some(ok) = a.agrees {
                let c = counts.entry(a.parameter).or_default();
                c.0 += usize::from(ok);
                c.1 += 1;
            }
        }
    }
    counts
        .into_iter()
        .map(|(p, (ok, n))| (p, 100.0 * ok as f64 / n as f64))
        .collect()
}

#[test]
fn the_lexicon_performed_on_signbot_reads_back_as_asl_lex_codes_it() {
    // `signbot sign check --against asl-lex` measured 100, 100, 95.9, 97.7, 96.6 and 95.9%
    // (hands, handshape, location, contact, movement, repetition). The floors are the
    // issue's goal, 95% on each: a compiler or checker that falls below it fails here.
    let got = agreement("signbot");
    for (p, floor) in [
        ("hands", 100.0),
        ("handshape", 100.0),
        ("location", 95.0),
        ("contact", 95.0),
        ("movement", 95.0),
        ("repetition", 95.0),
    ] {
        assert!(
            got[p] >= floor,
            "{p}: {:.1}% (floor {floor}%): {got:?}",
            got[p]
        );
    }
}

#[test]
fn sign_check_against_asl_lex_reads_common_signs_back_whole() {
    for word in ["thank you", "PLEASE", "hello", "water"] {
        let out = signbot_ok(&["sign", "check", word, "--against", "asl-lex"]);
        assert!(out.contains("retargeting scores"), "{out}");
        let rows: Vec<&str> = out.lines().skip(2).collect();
        assert_eq!(rows.len(), 6, "{out}");
        assert!(
            rows.iter().all(|r| r.contains(" yes")),
            "{word}: a parameter disagrees:\n{out}"
        );
    }
    // A hand-written sign is checked against the lexicon's codes of its name.
    let out = signbot_ok(&["sign", "check", "mother", "--against", "asl-lex"]);
    assert!(
        out.contains("Chin (chin)") && out.contains("chin ("),
        "{out}"
    );
    let out = signbot(&["sign", "check", "fs-a", "--against", "asl-lex"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("ASL-LEX codes no sign `fs-a`"),
        "{err}"
    );
}

#[test]
fn the_lexicon_draws_as_one_labelled_sheet() {
    let dir = scratch("lexicon-sheet");
    let png = dir.join("lexicon.png");
    let out = signbot_ok(&["render", "--lexicon", "--sheet", s(&png), "--columns", "20"]);
    assert!(out.contains("300 lexicon signs on signbot"), "{out}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // 20 columns by 15 rows of 203 × 199 px tiles.
    let size = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((size(16), size(20)), (4060, 2985));
}
