//! Property tests of every parser of outside data: arbitrary bytes, and real files damaged at
//! random (bytes flipped, inserted, deleted, the file cut short). Each must return a typed
//! error or a value, never panic. Case counts: `CASES` per property (README, Reliability).

mod common;

use common::*;
use proptest::prelude::*;
use signbot::config::Config;
use signbot::model::Model;
use signbot::motion::sign::Sign;
use signbot::motion::Clip;
use signbot::policy::contract::Contract;
use std::sync::OnceLock;

/// Cases per property.
const CASES: u32 = 256;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// One damage to a file: (kind, where as a fraction of the length, byte).
type Edit = (u8, f64, u8);

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec((0u8..4, 0.0f64..1.0, any::<u8>()), 1..8)
}

/// `base` with `edits` applied: flip a byte, insert one, delete a run, or cut the rest.
fn damage(base: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = base.to_vec();
    for &(kind, at, byte) in edits {
        let i = ((b.len() as f64) * at) as usize;
        match kind {
            0 if i < b.len() => b[i] ^= byte | 1,
            1 => b.insert(i.min(b.len()), byte),
            2 if i < b.len() => {
                let end = (i + 1 + byte as usize % 16).min(b.len());
                b.drain(i..end);
            }
            3 => b.truncate(i),
            _ => {}
        }
    }
    b
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn signbot_model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(Model::signbot)
}

fn read(path: &str) -> Vec<u8> {
    std::fs::read(root().join(path)).unwrap()
}

/// A small valid DeepMimic humanoid file: 44 values a frame, identity rotations.
fn deepmimic() -> String {
    let mut frame = vec![0.0333, 0.0, 0.9, 0.0];
    for joint in [4, 4, 4, 1, 4, 4, 1, 4, 1, 4, 4, 1] {
        frame.extend(if joint == 4 {
            vec![1.0, 0.0, 0.0, 0.0]
        } else {
            vec![0.2]
        });
    }
    frame.splice(4..4, [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(frame.len(), 44);
    serde_json::json!({"Loop": "wrap", "Frames": [frame.clone(), frame]}).to_string()
}

fn wave_json() -> String {
    let m = std::sync::Arc::new(Model::signbot());
    serde_json::to_string(&signbot::motion::demo::wave(&m)).unwrap()
}

#[test]
fn the_seeds_are_valid() {
    let m = signbot_model();
    signbot::motion::deepmimic::import_str(m, &deepmimic(), "seed", "seed").unwrap();
    Clip::from_json(&wave_json(), "seed").unwrap();
    Sign::from_toml(&text(&read("policies/father/sign.toml")), "seed")
        .unwrap()
        .compile(m, "seed")
        .unwrap();
    Contract::from_yaml(&text(&read("policies/father/policy.yaml"))).unwrap();
    Config::from_yaml(&text(&read("config/signbot.yaml")), "seed").unwrap();
    signbot::motion::pickle::parse(PICKLE).unwrap();
}

/// `{'a': [1, 2.5, 'x'], 'b': b'\x00\x01'}`, protocol 2, as Python writes it.
const PICKLE: &[u8] = b"\x80\x02}q\x00(X\x01\x00\x00\x00aq\x01]q\x02(K\x01G@\x04\x00\x00\x00\x00\x00\x00X\x01\x00\x00\x00xq\x03eX\x01\x00\x00\x00bq\x04c_codecs\nencode\nq\x05X\x02\x00\x00\x00\x00\x01q\x06X\x06\x00\x00\x00latin1q\x07\x86q\x08Rq\tu.";

proptest! {
    #![proptest_config(config())]

    #[test]
    fn deepmimic_files(e in edits(), junk in prop::collection::vec(any::<u8>(), 0..300)) {
        let m = signbot_model();
        let _ = signbot::motion::deepmimic::import_str(m, &text(&damage(deepmimic().as_bytes(), &e)), "f", "f");
        let _ = signbot::motion::deepmimic::import_str(m, &text(&junk), "f", "f");
    }

    #[test]
    fn clips(e in edits(), junk in prop::collection::vec(any::<u8>(), 0..300)) {
        let m = signbot_model();
        if let Ok(c) = Clip::from_json(&text(&damage(wave_json().as_bytes(), &e)), "c") {
            if let Ok(c) = c.conform(m, "c") {
                let _ = c.pose(0.5 * c.duration());
            }
        }
        let _ = Clip::from_json(&text(&junk), "c");
    }

    #[test]
    fn sign_files(e in edits()) {
        let m = signbot_model();
        let base = read("policies/father/sign.toml");
        if let Ok(s) = Sign::from_toml(&text(&damage(&base, &e)), "s") {
            let _ = s.compile(m, "s");
        }
    }

    #[test]
    fn policy_contracts(e in edits()) {
        let base = read("policies/father/policy.yaml");
        let _ = Contract::from_yaml(&text(&damage(&base, &e)));
    }

    #[test]
    fn policy_networks_cut_short_or_damaged(e in edits()) {
        // Through the front door: a damaged network never reaches tract (its hash is checked).
        let m = signbot_model();
        let dir = root().join("policies/father");
        let contract = Contract::from_yaml(&text(&read("policies/father/policy.yaml"))).unwrap();
        let onnx = damage(&read("policies/father/policy.onnx"), &e);
        let sign = text(&read("policies/father/sign.toml"));
        let r = signbot::policy::Policy::from_parts(contract, &onnx, m, 240.0, &sign, &dir);
        prop_assert!(r.is_err() || onnx == read("policies/father/policy.onnx"));
    }

    #[test]
    fn onnx_cut_short(at in 0.0f64..1.0) {
        // tract itself, on a truncated file: an error, not a panic.
        let onnx = read("policies/father/policy.onnx");
        let cut = &onnx[..(onnx.len() as f64 * at) as usize];
        let _ = signbot::policy::tract_plan(cut, 1, 242);
    }

    #[test]
    fn pickles(e in edits(), junk in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = signbot::motion::pickle::parse(&damage(PICKLE, &e));
        let _ = signbot::motion::pickle::parse(&junk);
    }

    #[test]
    fn parameter_files(e in edits()) {
        let base = read("config/signbot.yaml");
        let _ = Config::from_yaml(&text(&damage(&base, &e)), "p");
    }

    #[test]
    fn urdfs(e in edits()) {
        let base = read("urdf/robots/g1.urdf");
        let body = text(&read("urdf/robots/g1.body.yaml"));
        let _ = Model::from_parts(&body, "b", &text(&damage(&base, &e)), "u");
    }

    #[test]
    fn body_descriptions(e in edits()) {
        let urdf = text(&read("urdf/robots/gr1t2.urdf"));
        let base = read("urdf/robots/gr1t2.body.yaml");
        let _ = Model::from_parts(&text(&damage(&base, &e)), "b", &urdf, "u");
    }

    #[test]
    fn cdr_requests(e in edits(), junk in prop::collection::vec(any::<u8>(), 0..64)) {
        use signbot::interfaces::signbot::PerformSignRequest;
        let valid = signbot::interfaces::cdr_body(&PerformSignRequest {
            signs: vec!["father".into(), "J-O-H-N".into()],
            speed: 1.0,
        });
        for bytes in [damage(&valid, &e), junk] {
            let _ = cdr_encoding::from_bytes::<PerformSignRequest, byteorder::LittleEndian>(&bytes);
        }
    }
}

#[test]
fn oversized_cdr_lengths_are_refused_without_allocating_them() {
    use signbot::interfaces::signbot::PerformSignRequest;
    // A sequence claiming 2^31 strings, and one string claiming 2^31 bytes, with no data.
    for bytes in [
        vec![0xff, 0xff, 0xff, 0x7f],
        vec![0x01, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f, b'a'],
    ] {
        let r = cdr_encoding::from_bytes::<PerformSignRequest, byteorder::LittleEndian>(&bytes);
        assert!(r.is_err(), "{bytes:?}");
    }
}

#[test]
fn a_pickle_that_would_run_a_command_runs_nothing() {
    // `os.system('touch <marker>')` as Python pickles it (protocol 2): GLOBAL, the argument
    // tuple, REDUCE.
    let marker = scratch("pickle-exec").join("pwned");
    let _ = std::fs::remove_file(&marker);
    let command = format!("touch {}", marker.display());
    let mut p = b"\x80\x02cposix\nsystem\nX".to_vec();
    p.extend((command.len() as u32).to_le_bytes());
    p.extend(command.as_bytes());
    p.extend(b"\x85R.");
    let v = signbot::motion::pickle::parse(&p).expect("a well-formed pickle");
    assert!(format!("{v:?}").contains("Opaque"), "{v:?}");
    assert!(!marker.exists(), "the pickle ran a command");
    // BUILD on an object the reader does not know leaves it opaque too.
    let v = signbot::motion::pickle::parse(b"\x80\x02cos\nsystem\n)R}b.").unwrap();
    assert!(format!("{v:?}").contains("Opaque"), "{v:?}");
}
