//! Every bad input tried, as a user meets it: the command, what it prints, and that nothing was
//! written or lost. The table in `docs/bad-input.md` is generated here (`SIGNBOT_BLESS=1`
//! rewrites it) and checked against every run, so it stays true.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// One bad input: where it comes from, what it is, how to make it, the command, and the parts
/// of the message the user must see.
struct Case {
    kind: &'static str,
    what: &'static str,
    args: Vec<String>,
    /// Parts of the message, each of which must be in it: what is wrong (the field, line or
    /// value) and, where the message names one, the file.
    expect: Vec<String>,
    /// The command's output (the path after an output flag, see [`OUTPUT_FLAGS`]), if any:
    /// after the failure it must be exactly as it was before: still absent, or an existing
    /// folder with the same files, byte for byte, and nothing added.
    output: Option<PathBuf>,
}

/// The flags after which a signbot command names a file or folder it writes.
const OUTPUT_FLAGS: [&str; 6] = [
    "-o",
    "--output",
    "--out",
    "--out-dir",
    "--trace",
    "--record",
];

/// The path `a` writes to, if it names one.
fn output_of(a: &[String]) -> Option<PathBuf> {
    let at = a.iter().position(|x| OUTPUT_FLAGS.contains(&x.as_str()))?;
    Some(PathBuf::from(
        a.get(at + 1).expect("an output flag without its path"),
    ))
}

/// What is at a path: nothing, a file's bytes, or a folder's files (relative path and bytes,
/// sorted; sub-folders are listed with no bytes).
#[derive(PartialEq)]
enum Found {
    Nothing,
    File(Vec<u8>),
    Folder(Vec<(PathBuf, Option<Vec<u8>>)>),
}

fn found(p: &Path) -> Found {
    fn walk(root: &Path, d: &Path, out: &mut Vec<(PathBuf, Option<Vec<u8>>)>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().to_owned();
            if p.is_dir() {
                out.push((rel, None));
                walk(root, &p, out);
            } else {
                out.push((rel, Some(std::fs::read(&p).unwrap())));
            }
        }
    }
    if p.is_dir() {
        let mut files = Vec::new();
        walk(p, p, &mut files);
        files.sort();
        Found::Folder(files)
    } else if p.exists() {
        Found::File(std::fs::read(p).unwrap())
    } else {
        Found::Nothing
    }
}

impl std::fmt::Display for Found {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Found::Nothing => write!(f, "nothing"),
            Found::File(b) => write!(f, "a file of {} bytes", b.len()),
            Found::Folder(files) => {
                let names: Vec<String> =
                    files.iter().map(|(p, _)| p.display().to_string()).collect();
                write!(f, "a folder holding [{}]", names.join(", "))
            }
        }
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    s(&p).to_owned()
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// The cases, with their files made under `dir`.
fn cases(dir: &Path) -> Vec<Case> {
    let mut out = Vec::new();
    let mut add = |kind, what, a: Vec<String>, expect: &[&str]| {
        out.push(Case {
            kind,
            what,
            output: output_of(&a),
            args: a,
            expect: expect.iter().map(|e| e.to_string()).collect(),
        })
    };
    // The command line.
    add(
        "command line",
        "an unknown body",
        args(&["--body", "asimo", "model"]),
        &["no body `asimo`: the built-in bodies are"],
    );
    add(
        "command line",
        "a sign name that is a path",
        args(&["perform", "../etc/passwd"]),
        &["`../etc/passwd` is not a sign name"],
    );
    add(
        "command line",
        "an unknown sign",
        args(&["perform", "nosuchsign"]),
        &["no sign `nosuchsign`"],
    );
    add(
        "command line",
        "speed 0",
        args(&["perform", "yes", "--speed", "0"]),
        &["speed 0 is not in (0, 3]"],
    );
    add(
        "command line",
        "speed NaN",
        args(&["perform", "yes", "--speed", "nan"]),
        &["speed NaN is not in (0, 3]"],
    );
    let many: Vec<String> = std::iter::once("perform".to_string())
        .chain(std::iter::repeat_n("yes".to_string(), 70))
        .collect();
    add(
        "command line",
        "70 signs in one request",
        many,
        &["70 signs requested; at most 64"],
    );
    add(
        "command line",
        "a spelled word with an empty letter",
        args(&["perform", "J--N"]),
        &["sign 1 (`J--N`): empty letter at position 2"],
    );
    add(
        "command line",
        "nothing after fs-",
        args(&["perform", "fs-"]),
        &["nothing to spell after `fs-`"],
    );
    add(
        "command line",
        "a digit in a spelled word",
        args(&["perform", "fs-J0HN"]),
        &["`0` cannot be fingerspelled"],
    );
    add(
        "command line",
        "an unknown engine",
        args(&["--engine", "bullet", "model"]),
        &["invalid value 'bullet' for '--engine <ENGINE>'"],
    );
    add(
        "command line",
        "an evaluation of 0 steps",
        args(&["evaluate", "--sign", "yes", "--steps", "0"]),
        &["--steps: an evaluation needs at least one physics step, got 0"],
    );
    add(
        "command line",
        "a training budget of 0 samples",
        args(&[
            "train",
            "--sign",
            "yes",
            "--timesteps",
            "0",
            "--out",
            &format!("{}/t0", dir.display()),
        ]),
        &["train.total_timesteps must be at least 8192", "got 0"],
    );
    add(
        "command line",
        "a sign check of a sign that does not exist",
        args(&["sign", "check", "nosuchsign"]),
        &["no sign `nosuchsign`"],
    );

    // Parameter files.
    let cfg =
        |name: &str, body: &str| write(dir, name, &format!("signbot:\n  ros__parameters:\n{body}"));
    let p = cfg("unknown.yaml", "    sim: {physics_hz: 240.0, warp: 9}\n");
    add(
        "parameters",
        "an unknown key",
        args(&["--config", &p, "model"]),
        &[&p, "sim: unknown field `warp`, expected one of"],
    );
    let p = cfg("rate.yaml", "    sim: {physics_hz: -1.0}\n");
    add(
        "parameters",
        "a negative physics rate",
        args(&["--config", &p, "model"]),
        &[&format!(
            "{p}: sim.physics_hz must be a positive number (at most 100000), got -1"
        )],
    );
    let p = cfg("pd.yaml", "    sim: {engine: rapier, pd: stable_pd}\n");
    add(
        "parameters",
        "PyBullet's stable PD asked of rapier",
        args(&["--config", &p, "model"]),
        &[&format!(
            "{p}: sim.pd stable_pd needs sim.engine articulated"
        )],
    );
    let p = cfg("offset.yaml", "    sim: {root_offset: [0.0, .nan, 0.0]}\n");
    add(
        "parameters",
        "a root offset that is not a number",
        args(&["--config", &p, "model"]),
        &[&format!(
            "{p}: sim.root_offset must be three numbers within ±10 m, got [0.0, NaN, 0.0]"
        )],
    );
    let p = cfg("syntax.yaml", "    sim: {physics_hz: 240\n");
    add(
        "parameters",
        "broken YAML (a mapping never closed)",
        args(&["--config", &p, "model"]),
        &[&format!("{p}: did not find expected ',' or '}}' at line 4 column 1, while parsing a flow mapping at line 3 column 10")],
    );
    let p = cfg("type.yaml", "    sim: {physics_hz: [240]}\n");
    add(
        "parameters",
        "a number given as a list",
        args(&["--config", &p, "model"]),
        &[&format!("{p}: signbot.ros__parameters.sim.physics_hz: invalid type: sequence, expected f64 at line 3 column 23")],
    );
    let p = cfg("timeout.yaml", "    robot: {state_timeout: 0.0}\n");
    add(
        "parameters",
        "a robot watchdog of 0 s",
        args(&["--config", &p, "model"]),
        &[&format!(
            "{p}: robot.state_timeout must be in (0, 10], got 0"
        )],
    );
    let p = cfg(
        "topic.yaml",
        "    robot: {joint_states_topic: joint_states}\n",
    );
    add(
        "parameters",
        "a robot topic that is not a full name",
        args(&["--config", &p, "model"]),
        &[
            &format!("{p}: robot.joint_states_topic must be a full topic name"),
            "got `joint_states`",
        ],
    );

    // URDFs and body descriptions (copies of the built-in bodies, edited).
    let g1_urdf = std::fs::read_to_string(root().join("urdf/robots/g1.urdf")).unwrap();
    let g1_body = std::fs::read_to_string(root().join("urdf/robots/g1.body.yaml")).unwrap();
    let body = |name: &str, urdf: &str, desc: &str| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        write(&d, "g1.urdf", urdf);
        write(&d, "g1.body.yaml", desc)
    };
    let cut = &g1_urdf[..g1_urdf.len() / 2];
    add(
        "URDF",
        "cut in half",
        args(&["--body", &body("cut", cut, &g1_body), "model"]),
        &[&format!(
            "{}: not a valid URDF: No elements found",
            dir.join("cut/g1.urdf").display()
        )],
    );
    // The x of the first origin after `from` made NaN.
    let nan_after = |from: &str| {
        let at = g1_urdf.find(from).unwrap();
        let x = at + g1_urdf[at..].find("xyz=\"").unwrap() + 5;
        let end = x + g1_urdf[x..].find(' ').unwrap();
        format!("{}nan{}", &g1_urdf[..x], &g1_urdf[end..])
    };
    let nan = nan_after("<link name=\"pelvis\"");
    add(
        "URDF",
        "a NaN in a link's inertial origin",
        args(&["--body", &body("nan", &nan, &g1_body), "model"]),
        &[
            &format!(
                "{}: link `pelvis`: inertial origin xyz [NaN, ",
                dir.join("nan/g1.urdf").display()
            ),
            "is not a finite pose",
        ],
    );
    let nan = nan_after("<joint name=\"left_hip_pitch_joint\"");
    add(
        "URDF",
        "a NaN in a joint origin",
        args(&["--body", &body("nan-joint", &nan, &g1_body), "model"]),
        &[
            &format!(
                "{}: joint `left_hip_pitch_joint`: origin xyz [NaN, ",
                dir.join("nan-joint/g1.urdf").display()
            ),
            "is not a finite pose",
        ],
    );
    let floating = g1_urdf.replacen("<link name=\"pelvis\"", "<link name=\"world\"/><joint name=\"float\" type=\"floating\"><parent link=\"world\"/><child link=\"pelvis\"/></joint><link name=\"pelvis\"", 1);
    add(
        "URDF",
        "a floating root joint",
        args(&["--body", &body("float", &floating, &g1_body), "model"]),
        &[&format!(
            "{}: joint `float`: is floating: signbot drives a body whose root is fixed",
            dir.join("float/g1.urdf").display()
        )],
    );
    let g1 = |from: &str, to: &str| g1_body.replacen(from, to, 1);
    add(
        "body description",
        "a class naming a joint the URDF lacks",
        args(&[
            "--body",
            &body(
                "b1",
                &g1_urdf,
                &g1("[\"waist_*_joint\"]", "[\"waist_*_joint\", \"tail_joint\"]"),
            ),
            "model",
        ]),
        &[&format!(
            "{}: classes.chest.joints[1]: `tail_joint` matches no revolute joint of the URDF",
            dir.join("b1/g1.body.yaml").display()
        )],
    );
    add(
        "body description",
        "a hand map naming a joint the URDF lacks",
        args(&[
            "--body",
            &body(
                "b2",
                &g1_urdf,
                &g1("right_hand_index_1_joint]", "right_hand_index_2_joint]"),
            ),
            "model",
        ]),
        &[&format!("{}: hands.right.fingers.index[1]: `right_hand_index_2_joint` is not a revolute joint of the URDF", dir.join("b2/g1.body.yaml").display())],
    );
    add("body description", "a coupling of ratio 0", args(&["--body", &body("b3", &g1_urdf, &g1("      middle: [right_hand_middle_0_joint, right_hand_middle_1_joint]", "      middle: [right_hand_middle_0_joint, right_hand_middle_1_joint]\n    couplings:\n      right_hand_middle_1_joint: {joint: right_hand_middle_0_joint, ratio: 0.0}")), "model"]), &[&format!("{}: hands.right.couplings.right_hand_middle_1_joint.ratio: must be a non-zero number, got 0", dir.join("b3/g1.body.yaml").display())]);
    add(
        "body description",
        "hand axes that are not unit vectors",
        args(&[
            "--body",
            &body(
                "b4",
                &g1_urdf,
                &g1(
                    "axes: {fingers: [1.0, 0.0, 0.0]",
                    "axes: {fingers: [2.0, 0.0, 0.0]",
                ),
            ),
            "model",
        ]),
        &[&format!("{}: hands.right.axes.fingers: must be a unit vector, got [[2.0, 0.0, 0.0]] (length 2.0000)", dir.join("b4/g1.body.yaml").display())],
    );
    add(
        "body description",
        "a location on a link the URDF lacks",
        args(&[
            "--body",
            &body(
                "b5",
                &g1_urdf,
                &g1("forehead: {link: head_link", "forehead: {link: face_link"),
            ),
            "model",
        ]),
        &[&format!(
            "{}: locations.forehead.link: `face_link` is not a link of the URDF",
            dir.join("b5/g1.body.yaml").display()
        )],
    );

    // Clips and DeepMimic files.
    let clip = |name: &str, text: &str| write(dir, name, text);
    let p = clip(
        "empty.json",
        r#"{"format":"signbot-clip","version":1,"name":"e","fps":30.0,"loop":"none","joints":[],"frames":[]}"#,
    );
    add(
        "clip",
        "no frames",
        args(&["evaluate", "--motion", &p]),
        &[&format!("{p}: frames: the clip has no frames")],
    );
    let p = clip(
        "format.json",
        r#"{"format":"other","version":1,"name":"e","fps":30.0,"loop":"none","joints":["a"],"frames":[[0.0]]}"#,
    );
    add(
        "clip",
        "another format",
        args(&["evaluate", "--motion", &p]),
        &[&format!(
            "{p}: format: expected \"signbot-clip\", found \"other\""
        )],
    );
    let p = clip(
        "joint.json",
        r#"{"format":"signbot-clip","version":1,"name":"e","fps":30.0,"loop":"none","joints":["tail_joint"],"frames":[[0.0]]}"#,
    );
    add(
        "clip",
        "a joint the body lacks",
        args(&["evaluate", "--motion", &p]),
        &[&format!(
            "{p}: joints: `tail_joint` is not a joint of model `signbot`"
        )],
    );
    let p = clip(
        "width.json",
        r#"{"Loop":"wrap","Frames":[[0.03,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0]]}"#,
    );
    add(
        "DeepMimic",
        "20 values a frame (a quadruped's)",
        args(&[
            "import",
            "deepmimic",
            &p,
            "-o",
            &format!("{}/dm.json", dir.display()),
        ]),
        &[&format!(
            "{p}: frame 0: has 20 values; expected 44 (DeepMimic humanoid) or 76"
        )],
    );
    let p = clip("dm-empty.json", r#"{"Loop":"wrap","Frames":[]}"#);
    add(
        "DeepMimic",
        "no frames",
        args(&[
            "import",
            "deepmimic",
            &p,
            "-o",
            &format!("{}/dm.json", dir.display()),
        ]),
        &[&format!("{p}: Frames: the file has no frames")],
    );
    let p = clip("dm-text.json", "this is not JSON");
    add(
        "DeepMimic",
        "not JSON",
        args(&[
            "import",
            "deepmimic",
            &p,
            "-o",
            &format!("{}/dm.json", dir.display()),
        ]),
        &[&format!(
            "{p}: not valid JSON: expected ident at line 1 column 2"
        )],
    );

    // Sign files.
    let sign = |name: &str, key: &str| {
        write(
            dir,
            name,
            &format!("gloss = \"T\"\n[[key]]\nafter = 0.5\nright = {{ {key} }}\n"),
        )
    };
    let p = sign("shape.toml", "handshape = \"Q7\", location = \"chest\"");
    add(
        "sign file",
        "an unknown handshape",
        args(&[
            "sign",
            "compile",
            &p,
            "-o",
            &format!("{}/s.json", dir.display()),
        ]),
        &[&format!(
            "{p}: key 1, right.handshape: unknown handshape `Q7`"
        )],
    );
    let p = sign("far.toml", "location = \"chest\", offset = [1.5, 0.0, 0.0]");
    add(
        "sign file",
        "a place the hand cannot reach",
        args(&[
            "sign",
            "compile",
            &p,
            "-o",
            &format!("{}/s.json", dir.display()),
        ]),
        &[&format!(
            "{p}: key 1, right.location: the palm cannot reach chest + offset: it stays"
        )],
    );
    let p = sign("where.toml", "location = \"elbow\"");
    add(
        "sign file",
        "an unknown location",
        args(&[
            "sign",
            "compile",
            &p,
            "-o",
            &format!("{}/s.json", dir.display()),
        ]),
        &[&format!(
            "{p}: key 1, right.location: unknown location `elbow`"
        )],
    );
    add(
        "command line",
        "a word that names two signs",
        args(&["perform", "eat"]),
        &["`eat` could be `eat_1` (", "`eat_2` ("],
    );
    add(
        "command line",
        "a misspelt word",
        args(&["perform", "thank", "watr"]),
        &[
            "sign 2 (`watr`): no sign `watr`",
            "did you mean watch, water?",
        ],
    );
    // ASL-LEX's CSV, broken three ways.
    let header = "EntryID,LemmaID,SignFrequency(M),SignDuration(ms),Handshape.2.0,SignType.2.0,MinorLocation.2.0,MajorLocation.2.0";
    for (file, text, what, says) in [
        (
            "nocol.csv",
            "EntryID,LemmaID\nwater,water\n".to_owned(),
            "a CSV that is not ASL-LEX's",
            ":1: no column `SignFrequency(M)`",
        ),
        (
            "short.csv",
            format!("{header}\nwater,water,6.9,367,w,OneHanded,Chin,Head\nyou,you,6.9\n"),
            "a row with fields missing",
            ":3: 3 fields, the header has 8",
        ),
        (
            "shape.csv",
            format!("{header}\nwater,water,6.9,367,w2,OneHanded,Chin,Head\n"),
            "an unknown handshape code",
            ":2: entry `water`, column Handshape.2.0: `w2` is not a handshape of the library",
        ),
    ] {
        let p = write(dir, file, &text);
        add(
            "ASL-LEX",
            what,
            args(&[
                "import",
                "asl-lex",
                &p,
                "-o",
                &format!("{}/lex", dir.display()),
            ]),
            &[&format!("{p}{says}")],
        );
    }
    let p = write(dir, "toml.toml", "gloss = \"T\"\n[[key]\n");
    add(
        "sign file",
        "broken TOML",
        args(&[
            "sign",
            "compile",
            &p,
            "-o",
            &format!("{}/s.json", dir.display()),
        ]),
        &[&format!("{p}: TOML parse error at line 2, column 7")],
    );
    let p = sign(
        "joints.toml",
        "location = \"chest\", joints = { wrist_flexion_joint = 0.5 }",
    );
    add(
        "sign file",
        "signbot's joints asked of a robot",
        args(&[
            "--body",
            "gr1t2",
            "sign",
            "compile",
            &p,
            "-o",
            &format!("{}/s.json", dir.display()),
        ]),
        &[&format!(
            "{p}: key 1, right.joints: no joint `right_wrist_flexion_joint`"
        )],
    );

    // `.pose` files and FrankMocap pickles.
    let p = write(dir, "cut.pose", "\u{0}\u{0}\u{0}");
    add(
        ".pose",
        "three bytes",
        args(&[
            "import",
            "pose",
            &p,
            "-o",
            &format!("{}/p.json", dir.display()),
        ]),
        &[&format!(
            "{p}: file: byte 0: truncated in header.version: need 4 bytes, 3 left"
        )],
    );
    let fm = dir.join("frankmocap");
    std::fs::create_dir_all(&fm).unwrap();
    add(
        "FrankMocap",
        "a folder without predictions",
        args(&[
            "import",
            "frankmocap",
            s(&fm),
            "-o",
            &format!("{}/f.json", dir.display()),
        ]),
        &[&format!(
            "{}: folder: no NNNNN_prediction_result.pkl files",
            fm.display()
        )],
    );
    let fm2 = dir.join("frankmocap-bad");
    std::fs::create_dir_all(&fm2).unwrap();
    std::fs::write(fm2.join("00001_prediction_result.pkl"), b"\x80\x02\xff").unwrap();
    add(
        "FrankMocap",
        "a pickle with an unknown opcode",
        args(&[
            "import",
            "frankmocap",
            s(&fm2),
            "-o",
            &format!("{}/f.json", dir.display()),
        ]),
        &[&format!(
            "{}: pickle: byte 2: pickle opcode 0xff is not supported",
            fm2.join("00001_prediction_result.pkl").display()
        )],
    );

    // Policies.
    let signs = dir.join("signs");
    let father = signs.join("father");
    std::fs::create_dir_all(&father).unwrap();
    for f in ["sign.toml", "policy.yaml", "policy.onnx"] {
        std::fs::copy(root().join("policies/father").join(f), father.join(f)).unwrap();
    }
    let mut onnx = std::fs::read(father.join("policy.onnx")).unwrap();
    let last = onnx.len() - 1;
    onnx[last] ^= 1;
    let broken = signs.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    for f in ["sign.toml", "policy.yaml"] {
        std::fs::copy(father.join(f), broken.join(f)).unwrap();
    }
    std::fs::write(broken.join("policy.onnx"), onnx).unwrap();
    let yaml = std::fs::read_to_string(broken.join("policy.yaml")).unwrap();
    std::fs::write(
        broken.join("policy.yaml"),
        yaml.replace("sign: father", "sign: broken"),
    )
    .unwrap();
    add(
        "policy",
        "a network that does not match its contract's hash",
        args(&[
            "evaluate",
            "--sign",
            "broken",
            "--signs",
            s(&signs),
            "--controller",
            "policy",
        ]),
        &[
            &format!(
                "{}: `onnx.sha256` is ",
                broken.join("policy.yaml").display()
            ),
            "but the file policy.onnx hashes to",
        ],
    );
    let robot = father.join("gr1t2");
    std::fs::create_dir_all(&robot).unwrap();
    for f in ["policy.yaml", "policy.onnx"] {
        std::fs::copy(father.join(f), robot.join(f)).unwrap();
    }
    add(
        "policy",
        "signbot's policy put where GR1T2's goes",
        args(&[
            "--body",
            "gr1t2",
            "evaluate",
            "--sign",
            "father",
            "--signs",
            s(&signs),
            "--controller",
            "policy",
        ]),
        &[
            &format!(
                "{}: `body` is a policy trained on `signbot`",
                robot.join("policy.yaml").display()
            ),
            "but the body is `gr1t2`",
        ],
    );
    let edited = signs.join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    for f in ["policy.yaml", "policy.onnx"] {
        std::fs::copy(father.join(f), edited.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(father.join("sign.toml")).unwrap();
    std::fs::write(edited.join("sign.toml"), text + "\n# edited\n").unwrap();
    add(
        "policy",
        "a sign file edited since training",
        args(&[
            "evaluate",
            "--sign",
            "edited",
            "--signs",
            s(&signs),
            "--controller",
            "policy",
        ]),
        &[
            &format!(
                "{}: `reference.sign_sha256` is ",
                edited.join("policy.yaml").display()
            ),
            "but the sign file now hashes to",
        ],
    );

    // Recording: an existing bag is never overwritten.
    let bag = dir.join("bag");
    std::fs::create_dir_all(&bag).unwrap();
    std::fs::write(bag.join("metadata.yaml"), "precious").unwrap();
    add(
        "recording",
        "a bag folder that exists",
        args(&["perform", "yes", "--record", s(&bag)]),
        &[&format!(
            "{}: already exists and is not empty; choose a new folder",
            bag.display()
        )],
    );
    // An import's output is written only when the import succeeds.
    let p = write(dir, "bad-dm.json", "{\"Frames\": [[1, 2]]}");
    add(
        "DeepMimic",
        "a failed import leaves no output file",
        args(&[
            "import",
            "deepmimic",
            &p,
            "-o",
            &format!("{}/never.json", dir.display()),
        ]),
        &[&format!(
            "{p}: frame 0: has 2 values; expected 44 (DeepMimic humanoid) or 76"
        )],
    );
    out
}

#[test]
fn every_bad_input_gets_a_clear_error_and_loses_nothing() {
    let dir = scratch("bad-input");
    let cases = cases(&dir);
    assert!(cases.len() >= 40, "{} cases", cases.len());
    let shown_dir = dir.display().to_string();
    let mut table = String::from(
        "# Bad input\n\nGenerated by `tests/bad_input.rs` (`SIGNBOT_BLESS=1 cargo test --test bad_input` \
         rewrites it); every run checks that each input still gives this message. Every command \
         exits with status 1 (2: a command line clap cannot parse), no command panics, and \
         nothing already written is lost or overwritten. `DIR` is the test's scratch folder.\n\n\
         | from | bad input | command | exit | what the user sees |\n|---|---|---|---:|---|\n",
    );
    for c in &cases {
        let a: Vec<&str> = c.args.iter().map(|s| s.as_str()).collect();
        let before = c.output.as_deref().map(found);
        let out = signbot(&a);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        // 2 is clap's status for a command line it cannot parse; every other refusal is 1.
        let code = out.status.code();
        assert!(
            code == Some(1) || (code == Some(2) && err.contains("--help")),
            "{}: {code:?} {err}",
            c.what
        );
        assert!(!err.contains("panicked"), "{}: {err}", c.what);
        for e in &c.expect {
            assert!(
                err.contains(e.as_str()),
                "{}: expected `{e}` in: {err}",
                c.what
            );
        }
        if let (Some(p), Some(before)) = (&c.output, &before) {
            let after = found(p);
            assert!(
                after == *before,
                "{}: {} was written: it was {before}, it is {after}{}",
                c.what,
                p.display(),
                if after.to_string() == before.to_string() {
                    " (a file's bytes changed)"
                } else {
                    ""
                }
            );
        }
        let line = err
            .lines()
            .find(|l| l.starts_with("error"))
            .unwrap_or_else(|| err.lines().next().unwrap_or(""));
        let mut line = line.replace(&shown_dir, "DIR");
        if line.chars().count() > 180 {
            line = line.chars().take(180).collect::<String>() + " …";
        }
        let mut command = format!("signbot {}", a.join(" ")).replace(&shown_dir, "DIR");
        if command.len() > 90 {
            command = command.chars().take(90).collect::<String>() + " …";
        }
        let cell = |t: &str| t.replace('|', "\\|").replace('`', "'");
        table.push_str(&format!(
            "| {} | {} | `{}` | {} | {} |\n",
            c.kind,
            c.what,
            cell(&command),
            code.unwrap_or(-1),
            cell(&line)
        ));
    }
    let path = root().join("docs/bad-input.md");
    if std::env::var_os("SIGNBOT_BLESS").is_some() {
        std::fs::write(&path, &table).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        committed, table,
        "docs/bad-input.md is out of date: run SIGNBOT_BLESS=1 cargo test --test bad_input"
    );
}
