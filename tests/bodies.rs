//! The bodies signbot drives: its own and two real robots (Fourier GR1T2, Unitree G1), each a
//! URDF and a body description. Every built-in body loads and classifies every joint of its
//! URDF; bad descriptions and URDFs are refused naming the file and the field.

mod common;

use common::*;
use signbot::model::{Model, BODIES};

/// The revolute joints of a URDF file, read with a plain scan (not signbot's reader).
fn revolutes(urdf: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join(urdf)).unwrap();
    let mut names = Vec::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("<joint ") {
        rest = &rest[i + 7..];
        let tag = &rest[..rest.find('>').unwrap()];
        let attr = |name: &str| {
            let start = tag.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
            tag[start..start + tag[start..].find('"').unwrap()].to_string()
        };
        if attr("type") == "revolute" {
            names.push(attr("name"));
        }
    }
    names
}

#[test]
fn every_built_in_body_loads_and_classifies_every_joint() {
    for b in &BODIES {
        // The texts built into the binary are the files in the repository.
        assert_eq!(
            std::fs::read_to_string(root().join(b.urdf.0)).unwrap(),
            b.urdf.1
        );
        let model = Model::body(b.name).unwrap();
        let want = revolutes(b.urdf.0);
        assert!(want.len() >= 40, "{}: {} joints", b.name, want.len());
        assert_eq!(model.dof_names(), want, "{}", b.name);
        // Every joint within its limits at zero (zero at one end, as a finger's or an elbow's
        // [0, x]) or with limits around zero, so the zero pose is all zeros; effort and
        // velocity limits positive.
        for d in model.dofs() {
            assert!(
                d.lower <= 0.0 && 0.0 <= d.upper && d.lower < d.upper,
                "{}: {}: limits [{}, {}]",
                b.name,
                d.name,
                d.lower,
                d.upper
            );
            assert!(
                d.effort > 0.0 && d.velocity > 0.0,
                "{}: {}: effort {}, velocity {}",
                b.name,
                d.name,
                d.effort,
                d.velocity
            );
        }
        assert!(model.zero_pose().iter().all(|q| *q == 0.0), "{}", b.name);
        // Both hands with a thumb and index and middle fingertips; the right hand is on the
        // right (the robot faces +x, so right is -y).
        let q = model.zero_pose();
        let poses = model.link_poses(&q);
        let site = |side: &str, name: &str| {
            let hand = model.hand(side).unwrap();
            let s = hand
                .sites
                .get(name)
                .unwrap_or_else(|| panic!("{} {side} {name}", b.name));
            model.site_position(s, &poses)
        };
        for name in ["wrist", "palm", "thumb_tip", "index_tip", "middle_tip"] {
            let (r, l) = (site("right", name), site("left", name));
            assert!(
                r.y < l.y - 0.05,
                "{} {name}: right {r:?}, left {l:?}",
                b.name
            );
        }
        // The face: forehead above nose above mouth above chin, all above the chest.
        let at = |name: &str| {
            let s = model.location(name).unwrap();
            model.site_position(s, &poses).z
        };
        let zs = [
            at("forehead"),
            at("nose"),
            at("mouth"),
            at("chin"),
            at("chest"),
        ];
        assert!(zs.windows(2).all(|w| w[0] > w[1]), "{}: {zs:?}", b.name);
    }
}

#[test]
fn model_lists_the_robots_joints_with_their_classes() {
    for (body, joints) in [("gr1t2", 56), ("g1", 43)] {
        let out = signbot_ok(&["--body", body, "model"]);
        let mut lines = out.lines();
        assert!(
            lines.next().unwrap().contains(&format!("{joints} DoF")),
            "{out}"
        );
        lines.next();
        // The joints, then after a blank line the body's places.
        let rows: Vec<Vec<&str>> = lines
            .by_ref()
            .take_while(|l| !l.is_empty())
            .map(|l| l.split_whitespace().collect())
            .collect();
        assert_eq!(rows.len(), joints, "{out}");
        let places: Vec<&str> = lines
            .skip(1)
            .filter_map(|l| l.split_whitespace().next())
            .collect();
        for p in [
            "forehead",
            "right_eye",
            "under_chin",
            "left_shoulder_top",
            "waist",
        ] {
            assert!(places.contains(&p), "{body}: no place {p} in {places:?}");
        }
        let urdf = BODIES.iter().find(|b| b.name == body).unwrap().urdf.0;
        for (row, name) in rows.iter().zip(revolutes(urdf)) {
            assert_eq!(row[0], name);
        }
        let class_of = |joint: &str| rows.iter().find(|r| r[0] == joint).unwrap()[1];
        let knee = if body == "g1" {
            "left_knee_joint"
        } else {
            "left_knee_pitch_joint"
        };
        assert_eq!(class_of(knee), "leg");
        assert_eq!(class_of("right_shoulder_pitch_joint"), "shoulder");
        assert_eq!(class_of("waist_yaw_joint"), "chest");
    }
    let out = signbot_ok(&["--body", "gr1t2", "model"]);
    for (joint, class) in [
        ("R_thumb_proximal_yaw_joint", "thumb_opposition"),
        ("R_index_metacarpal_joint", "finger_abduction"),
        ("R_pinky_intermediate_joint", "finger"),
        ("right_wrist_yaw_joint", "forearm"),
        ("head_yaw_joint", "neck"),
    ] {
        assert!(
            out.lines()
                .any(|l| l.starts_with(joint) && l.split_whitespace().nth(1) == Some(class)),
            "{joint}: {out}"
        );
    }
}

#[test]
fn model_json_gives_each_joint_its_class_gains_and_limits() {
    for b in BODIES {
        let m = Model::body(b.name).unwrap();
        let out: serde_json::Value =
            serde_json::from_str(&signbot_ok(&["--body", b.name, "model", "--json"])).unwrap();
        assert_eq!(out["name"], b.name);
        assert_eq!(out["dofs"], m.ndofs());
        // A robot's servo, for the MuJoCo robot of benches/mujoco_robot.py; none on signbot's.
        match m.servo() {
            Some(s) => {
                assert_eq!(out["servo"]["rate_hz"].as_f64(), Some(s.rate_hz));
                assert_eq!(
                    out["servo"]["state_rate_hz"].as_f64(),
                    Some(s.state_rate_hz)
                );
                assert_eq!(
                    out["servo"]["command_latency_s"].as_f64(),
                    Some(s.command_latency_s)
                );
            }
            None => assert!(out["servo"].is_null(), "{}", out["servo"]),
        }
        let joints = out["joints"].as_array().unwrap();
        let names: Vec<&str> = joints.iter().map(|j| j["name"].as_str().unwrap()).collect();
        assert_eq!(names, m.dof_names(), "{}: the order of ~/commands", b.name);
        for (j, d) in joints.iter().zip(m.dofs()) {
            let pd = &m.gains()[&d.class];
            assert_eq!(j["class"], d.class.key(), "{j}");
            assert_eq!(
                (j["kp"].as_f64(), j["kd"].as_f64(), j["max_torque"].as_f64()),
                (Some(pd.kp), Some(pd.kd), Some(pd.max_torque)),
                "{j}"
            );
            assert_eq!(
                (
                    j["armature"].as_f64(),
                    j["coulomb_friction"].as_f64(),
                    j["viscous_friction"].as_f64()
                ),
                (
                    Some(pd.armature),
                    Some(pd.coulomb_friction),
                    Some(pd.viscous_friction)
                ),
                "{j}"
            );
            assert_eq!(
                (j["lower"].as_f64(), j["upper"].as_f64()),
                (Some(d.lower), Some(d.upper)),
                "{j}"
            );
        }
    }
}

/// A copy of a built-in body in a scratch folder, with `edit` applied to its description.
fn edited(name: &str, body: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let b = BODIES.iter().find(|b| b.name == body).unwrap();
    let dir = scratch(name);
    let urdf = std::path::Path::new(b.urdf.0).file_name().unwrap();
    std::fs::write(dir.join(urdf), b.urdf.1).unwrap();
    let path = dir.join(format!("{body}.body.yaml"));
    std::fs::write(&path, edit(b.description.1.to_string())).unwrap();
    path
}

#[test]
fn bad_bodies_are_refused_naming_the_file_and_the_field() {
    let cases: Vec<(&str, std::path::PathBuf, &str)> = vec![
        (
            "a class naming a joint the URDF lacks",
            edited("body-unknown-joint", "gr1t2", |t| {
                t.replace("[\"waist_*_joint\"]", "[\"waist_*_joint\", \"tail_joint\"]")
            }),
            "classes.chest.joints[1]: `tail_joint` matches no revolute joint",
        ),
        (
            "a hand map with an unknown joint",
            edited("body-unknown-arm", "g1", |t| {
                t.replacen(
                    "right_elbow_joint, right_wrist_roll",
                    "right_ulna_joint, right_wrist_roll",
                    1,
                )
            }),
            "hands.right.arm[3]: `right_ulna_joint` is not a revolute joint of the URDF",
        ),
        (
            "a site on a link the URDF lacks",
            edited("body-unknown-link", "gr1t2", |t| {
                t.replace(
                    "link: head_yaw_link, offset: [0.137",
                    "link: face_link, offset: [0.137",
                )
            }),
            "locations.nose.link: `face_link` is not a link of the URDF",
        ),
        (
            "the hand limits left out",
            edited("body-no-limits", "gr1t2", |t| {
                t.replace("  \"{S}_*_joint\": {effort: 1.0, velocity: 5.0}\n", "")
            }),
            "limits: the URDF gives joint `L_thumb_proximal_yaw_joint` effort 0 and velocity 0",
        ),
        (
            "a torque above the URDF's effort",
            edited("body-torque", "g1", |t| {
                t.replace("max_torque: 2.4,", "max_torque: 20.0,")
            }),
            "classes.thumb_opposition.max_torque: 20 N·m exceeds the URDF effort limit",
        ),
        (
            "a finger of the hand map naming a joint the URDF lacks",
            edited("body-unknown-finger-joint", "g1", |t| {
                t.replacen("right_hand_index_1_joint]", "right_hand_index_2_joint]", 1)
            }),
            "hands.right.fingers.index[1]: `right_hand_index_2_joint` is not a revolute joint of the URDF",
        ),
        (
            "a finger the hand map does not know",
            edited("body-unknown-finger", "g1", |t| {
                t.replacen("      middle: [right_hand_middle", "      pinkie: [right_hand_middle", 1)
            }),
            "hands.right.fingers.pinkie: unknown finger `pinkie`; use thumb, index, middle, ring, little",
        ),
        (
            "a coupling to a joint outside the hand map",
            edited("body-bad-coupling", "gr1t2", |t| {
                t.replacen(
                    "{joint: \"{S}_index_proximal_joint\", ratio: 0.975}",
                    "{joint: \"{side}_elbow_pitch_joint\", ratio: 0.975}",
                    1,
                )
            }),
            "hands.{side}.couplings.{S}_index_intermediate_joint.joint: `right_elbow_pitch_joint` is in no finger of the hand map",
        ),
        (
            "a servo with no rate",
            edited("body-servo-rate", "g1", |t| {
                t.replacen("\n  rate_hz: 500.0\n", "\n  rate_hz: 0.0\n", 1)
            }),
            "servo.rate_hz: must be a positive number, got 0",
        ),
        (
            "a servo that does not say where its values come from",
            edited("body-servo-source", "gr1t2", |t| {
                let blank = |l: &str| if l.starts_with("  source:") { "  source: \" \"" } else { l }.to_owned();
                t.lines().map(blank).collect::<Vec<_>>().join("\n")
            }),
            "servo.source: must say where the values come from",
        ),
        (
            "a negative armature",
            edited("body-armature", "g1", |t| {
                t.replace("armature: 0.00425,", "armature: -0.00425,")
            }),
            "classes.wrist.armature: must be >= 0, got -0.00425",
        ),
        (
            "hand axes that are not at right angles",
            edited("body-bad-axes", "gr1t2", |t| {
                t.replace("thumb: [1.0, 0.0, 0.0]}", "thumb: [0.0, 0.0, 1.0]}")
            }),
            "hands.{side}.axes.thumb: must be at right angles to `fingers`",
        ),
    ];
    for (what, path, want) in cases {
        let out = signbot(&["--body", s(&path), "model"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what}: {err}");
        assert!(
            err.contains(s(&path)),
            "{what}: the file is not named: {err}"
        );
        assert!(err.contains(want), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    let out = signbot(&["--body", "asimo", "model"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no body `asimo`") && err.contains("signbot, gr1t2, g1"),
        "{err}"
    );
}

#[test]
fn urdfs_with_a_floating_root_or_a_loop_are_refused() {
    let b = &BODIES[2];
    let floating = b.urdf.1.replacen(
        "<link name=\"pelvis\">",
        "<link name=\"world\"/>\n  <joint name=\"floating_base_joint\" type=\"floating\">\n    <parent link=\"world\"/>\n    <child link=\"pelvis\"/>\n  </joint>\n  <link name=\"pelvis\">",
        1,
    );
    let err = Model::from_parts(b.description.1, "g1.body.yaml", &floating, "g1.urdf")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with("g1.urdf: ")
            && err.contains("floating_base_joint")
            && err.contains("is floating"),
        "{err}"
    );
    // A loop: the left hand also hangs from the right wrist.
    let looped = b.urdf.1.replacen(
        "</robot>",
        "  <joint name=\"loop_joint\" type=\"fixed\">\n    <parent link=\"right_wrist_yaw_link\"/>\n    <child link=\"left_hand_palm_link\"/>\n  </joint>\n</robot>",
        1,
    );
    let err = Model::from_parts(b.description.1, "g1.body.yaml", &looped, "g1.urdf")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with("g1.urdf: ")
            && err.contains("left_hand_palm_link")
            && err.contains("two parent joints"),
        "{err}"
    );
}

#[test]
fn output_closed_early_ends_quietly() {
    use std::process::{Command, Stdio};
    // As `signbot --body gr1t2 model | head -0` does: the reader is gone before the first
    // line is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(["--body", "gr1t2", "model"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(out.status.code(), Some(101), "{err}");
    // Quietly: nothing on stderr either.
    assert!(err.is_empty(), "{err}");
}

#[test]
fn the_simulator_holds_each_robot_in_its_zero_pose() {
    use signbot::config::SimConfig;
    use signbot::sim::Sim;
    for name in ["gr1t2", "g1"] {
        let model = std::sync::Arc::new(Model::body(name).unwrap());
        let mut sim = Sim::new(&model, &SimConfig::default()).unwrap();
        // One second at 240 Hz under PD toward the zero pose, against gravity.
        for _ in 0..240 {
            sim.step().unwrap();
        }
        let worst = model
            .dofs()
            .iter()
            .zip(sim.positions())
            .map(|(d, q)| (q - d.clamp(0.0)).abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: worst joint {worst:.4} rad from its target after 1 s");
        // Gravity sags each joint by its load over kp; the light hands and the held legs
        // stay within a few degrees.
        assert!(
            worst < 0.1,
            "{name}: a joint is {worst} rad from its target"
        );
    }
}

#[test]
fn servo_leads_are_each_robots_latency_and_damping_over_stiffness() {
    use signbot::imitation::servo_leads;
    assert!(servo_leads(&Model::body("signbot").unwrap()).is_empty());
    for name in ["gr1t2", "g1"] {
        let model = Model::body(name).unwrap();
        let servo = model.servo().unwrap().clone();
        let leads = servo_leads(&model);
        assert_eq!(leads.len(), model.ndofs());
        for (d, lead) in leads.iter().enumerate() {
            let pd = model.pd(d);
            // Neither robot's forward position controller carries a velocity, so its servo
            // damps toward zero velocity: the damping counts.
            assert!(!servo.velocity_feedforward);
            let want = servo.command_latency_s + (pd.kd + pd.viscous_friction) / pd.kp;
            assert!(
                (lead - want).abs() < 1e-12,
                "{name} {}",
                model.dofs()[d].name
            );
        }
    }
}

#[test]
fn a_robot_retargeted_ahead_by_its_servo_lag_and_through_its_inverse_follows_the_sign_closer() {
    // The same sign on each robot's simulated servo, retargeted plainly, with the lead, and
    // through the servo's inverse: each must bring the robot nearer the reference, by a
    // margin (measured: GR1T2's FATHER 1494.8 -> 1804.7 -> 1998.4, G1's 1801.9 -> 1860.7
    // -> 1999.7 of 2000), and change nothing on signbot's body, which has no servo.
    let dir = scratch("servo-lead");
    let config = |name: &str, retarget: &str| {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!("signbot:\n  ros__parameters:\n    retarget: {retarget}\n"),
        )
        .unwrap();
        path
    };
    let plain = config("plain.yaml", "{servo_lead: false}");
    let lead = config("lead.yaml", "{inverse_dynamics: false}");
    let score = |body: &str, config: Option<&std::path::Path>| -> f64 {
        let mut args = vec!["--body", body];
        if let Some(c) = config {
            args.extend(["--config", c.to_str().unwrap()]);
        }
        args.extend([
            "evaluate",
            "--sign",
            "father",
            "--controller",
            "retarget",
            "--json",
        ]);
        signbot_json(&args)["score"].as_f64().unwrap()
    };
    for (body, by_lead, by_inverse) in [("gr1t2", 200.0, 100.0), ("g1", 30.0, 50.0)] {
        let (without, with_lead) = (score(body, Some(&plain)), score(body, Some(&lead)));
        let inverse = score(body, None);
        assert!(
            with_lead > without + by_lead && inverse > with_lead + by_inverse,
            "{body}: {without} plain, {with_lead} with the lead, {inverse} through the inverse"
        );
    }
    let own = score("signbot", None);
    assert_eq!(own, score("signbot", Some(&plain)));
    assert_eq!(own, score("signbot", Some(&lead)));
}

#[test]
fn a_robot_commanded_through_its_servos_inverse_holds_its_arms_up_against_gravity() {
    // Both arms held forward and bent, on each robot's simulated servo: with the lead alone
    // a PD servo sags until its error carries the arm's weight (a held pose has no lag to
    // lead); through the servo's inverse the target sits the weight over kp above the
    // pose and the joints stay on it. Every target stays within its joint's limits.
    use signbot::config::{RetargetConfig, SimConfig};
    use signbot::imitation::{Command, Controller, Retarget};
    use signbot::motion::{Clip, LoopMode};
    use signbot::sim::Sim;
    for name in ["gr1t2", "g1"] {
        let model = std::sync::Arc::new(Model::body(name).unwrap());
        let pose: Vec<f64> = model
            .dofs()
            .iter()
            .map(|d| {
                let q = if d.name.contains("shoulder_pitch") {
                    -1.2
                } else if d.name.contains("elbow") {
                    0.8
                } else {
                    0.0
                };
                d.clamp(q)
            })
            .collect();
        let joints = model.dofs().iter().map(|d| d.name.clone()).collect();
        let held = Clip::new(
            "held",
            60.0,
            LoopMode::None,
            joints,
            vec![pose.clone(); 2],
            "test",
        )
        .unwrap();
        let worst_sag = |config: &RetargetConfig| -> f64 {
            let mut sim = Sim::new(&model, &SimConfig::default()).unwrap();
            sim.set_state(&pose, &vec![0.0; model.ndofs()]).unwrap();
            let mut ctl = Retarget::for_body(config, &model);
            let mut cmd = Command::zeros(model.ndofs());
            for k in 0..480 {
                let t_next = (k + 1) as f64 * sim.dt();
                ctl.command(&sim.measured_state(), &held, t_next, &mut cmd)
                    .unwrap();
                for (d, c) in model.dofs().iter().zip(&cmd.positions) {
                    assert!(
                        *c >= d.lower && *c <= d.upper,
                        "{name}: target {c} for {} outside [{}, {}]",
                        d.name,
                        d.lower,
                        d.upper
                    );
                }
                sim.set_targets(&cmd.positions).unwrap();
                sim.step().unwrap();
            }
            let (worst, joint) = sim
                .positions()
                .iter()
                .zip(&pose)
                .zip(model.dofs())
                .map(|((q, p), d)| ((q - p).abs(), d.name.as_str()))
                .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
            eprintln!("{name}: worst joint {joint}, {worst:.4} rad off");
            worst
        };
        let lead_only = RetargetConfig {
            inverse_dynamics: false,
            ..RetargetConfig::default()
        };
        let (inverse, lead) = (worst_sag(&RetargetConfig::default()), worst_sag(&lead_only));
        eprintln!("{name}: worst joint {lead:.4} rad off the held pose by the lead, {inverse:.4} through the inverse");
        assert!(
            inverse < 0.2 * lead && inverse < 0.01,
            "{name}: {inverse} rad through the inverse, {lead} by the lead alone"
        );
    }
}

#[test]
fn the_servo_inverse_asks_no_motor_for_more_than_its_torque_limit() {
    // GR1T2's right wrist turned 1.6 rad in 0.25 s and back: faster than its servo (kp 10,
    // 13 N·m) can follow. Where a target is inside the joint's limits, what it asks of the
    // motor on the reference, kp (u − q) − kd q̇, stays within the motor's limit, and the
    // limit is reached (the reference does ask for more).
    use signbot::config::RetargetConfig;
    use signbot::imitation::{Command, Controller, Retarget, State};
    use signbot::motion::{Clip, LoopMode};
    let model = Model::body("gr1t2").unwrap();
    let yaw = model.dof("right_wrist_yaw_joint").unwrap();
    let frames: Vec<Vec<f64>> = [-1.3, -2.9, -1.3]
        .iter()
        .map(|&q| {
            let mut f = model.zero_pose();
            f[yaw] = q;
            f
        })
        .collect();
    let joints = model.dofs().iter().map(|d| d.name.clone()).collect();
    let clip = Clip::new("twist", 4.0, LoopMode::None, joints, frames, "test").unwrap();
    let mut ctl = Retarget::for_body(&RetargetConfig::default(), &model);
    let latency = model.servo().unwrap().command_latency_s;
    let pd = model.pd(yaw);
    let (d, n) = (&model.dofs()[yaw], model.ndofs());
    let (mut cmd, mut q, mut qd) = (Command::zeros(n), vec![0.0; n], vec![0.0; n]);
    let zeros = vec![0.0; n];
    let mut most: f64 = 0.0;
    for k in 0..120 {
        let t = k as f64 / 240.0;
        let state = State {
            time: t,
            dt: 1.0 / 240.0,
            positions: &zeros,
            velocities: &zeros,
        };
        ctl.command(&state, &clip, t + 1.0 / 240.0, &mut cmd)
            .unwrap();
        let u = cmd.positions[yaw];
        if u <= d.lower || u >= d.upper {
            continue;
        }
        clip.pose_into(t + 1.0 / 240.0 + latency, &mut q);
        clip.velocity_into(t + 1.0 / 240.0 + latency, &mut qd);
        let motor = pd.kp * (u - q[yaw]) - pd.kd * qd[yaw];
        assert!(
            motor.abs() <= pd.max_torque + 1e-9,
            "t {t}: the motor is asked {motor} N·m, its limit {}",
            pd.max_torque
        );
        most = most.max(motor.abs());
    }
    assert!(
        (most - pd.max_torque).abs() < 1e-9,
        "at most {most} of {} N·m",
        pd.max_torque
    );
}

#[test]
fn sign_check_places_the_hand_on_each_robot_and_says_what_it_cannot_form() {
    for body in ["gr1t2", "g1"] {
        let v = signbot_json(&["sign", "check", "father", "--body", body, "--json"]);
        assert_eq!(v["body"], body);
        let hands = v["hands"].as_array().unwrap();
        let taps: Vec<&serde_json::Value> = hands
            .iter()
            .filter(|h| h["key"].as_str().unwrap().contains("tap") && h["side"] == "right")
            .collect();
        assert_eq!(taps.len(), 2, "{v}");
        for t in taps {
            assert_eq!(t["site"], "thumb_tip");
            assert_eq!(t["location"], "forehead");
            let d = t["location_error"].as_f64().unwrap();
            assert!(
                d < 0.02,
                "{body}: the thumb tip stays {d} m from the forehead"
            );
            assert!(t["palm_error_deg"].as_f64().unwrap() < 10.0, "{t}");
            // FATHER's open 5-hand extends every finger: G1 has no ring or little finger.
            let lacking: Vec<&str> = t["cannot_form"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_str().unwrap())
                .collect();
            let expected: &[&str] = if body == "g1" {
                &["ring", "little"]
            } else {
                &[]
            };
            assert_eq!(lacking, expected, "{body}");
        }
    }
    // A letter recorded on signbot's body is carried over, and checked frame by frame.
    // The check covers the whole clip, both wrists placed relative to their shoulders: measured
    // worst 0.02 mm (right) and 9.5 mm (left), palms within 0.1°.
    let v = signbot_json(&["sign", "check", "fs-b", "--body", "gr1t2", "--json"]);
    let clip = signbot::motion::Clip::load(&root().join("policies/fs-b/clip.json")).unwrap();
    let duration = v["duration"].as_f64().unwrap();
    assert!(
        (duration - clip.frames.len() as f64 / clip.fps).abs() < 1e-9,
        "{duration} s checked of {} frames at {} fps",
        clip.frames.len(),
        clip.fps
    );
    let hands = v["hands"].as_array().unwrap();
    let sides: Vec<&str> = hands.iter().map(|h| h["side"].as_str().unwrap()).collect();
    assert_eq!(sides, ["right", "left"], "{v}");
    for h in hands {
        assert_eq!(h["key"], "clip", "{h}");
        assert_eq!(h["site"], "wrist", "{h}");
        assert_eq!(
            h["location"],
            format!("{}_shoulder", h["side"].as_str().unwrap())
        );
        assert!(h["location_error"].as_f64().unwrap() < 0.02, "{h}");
        assert!(h["palm_error_deg"].as_f64().unwrap() < 10.0, "{h}");
    }
    // A key that sets signbot's own joints is refused on a robot, naming the joint.
    let dir = scratch("sign-joints");
    let path = dir.join("nod.toml");
    std::fs::write(
        &path,
        "gloss = \"NOD\"\n[[key]]\nafter = 0.5\nright = { location = \"chest\", joints = { wrist_flexion_joint = 0.5 } }\n",
    )
    .unwrap();
    let out = signbot(&["sign", "check", s(&path), "--body", "gr1t2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("right.joints") && err.contains("no joint `right_wrist_flexion_joint`"),
        "{err}"
    );
}

/// Retargeting through an identified servo: on a GR1T2 three times as stiff as described,
/// with a 15 ms round trip (signbot's simulation, varied as `sim::identify` replays a fit),
/// commanding through that servo's inverse follows YES closer than through the
/// description's, which asks the stiff servo for three times the offset it needs (1784.0
/// through the description, 1982.0 through the fit, of 2000).
#[test]
fn retargeting_through_an_identified_servo_follows_a_robot_unlike_its_description() {
    use signbot::config::{IdentifiedServo, RetargetConfig, RewardConfig, SimConfig};
    use signbot::imitation::{evaluate, Retarget, Reward};
    use signbot::sim::{identify, Sim};
    use std::sync::Arc;
    let model = Arc::new(Model::body("gr1t2").unwrap());
    let (clip, _) =
        signbot::motion::library::clip(&root().join("policies"), "yes", &model).unwrap();
    let stiff = IdentifiedServo {
        gain: 3.0,
        latency_s: 0.015,
        ..IdentifiedServo::default()
    };
    let config = SimConfig::default();
    let reward = Reward::new(&model, &RewardConfig::default()).unwrap();
    let score = |servo: Option<IdentifiedServo>| {
        let mut sim = Sim::new(&model, &config).unwrap();
        sim.vary(&identify::variation(&model, config.physics_hz, &stiff))
            .unwrap();
        let retarget = RetargetConfig {
            servo,
            ..RetargetConfig::default()
        };
        let mut controller = Retarget::for_body(&retarget, &model);
        evaluate(&mut sim, &clip, &mut controller, &reward, 2000)
            .unwrap()
            .score
    };
    let (described, fitted) = (score(None), score(Some(stiff.clone())));
    eprintln!("YES on a stiff GR1T2: {described:.1} described, {fitted:.1} fitted");
    assert!(
        fitted > described + 50.0 && fitted > 1900.0,
        "YES on a stiff GR1T2: {described:.1} through the description, {fitted:.1} through the fit"
    );
}

#[test]
fn an_identified_servo_naming_a_class_the_body_lacks_is_refused() {
    use signbot::config::{IdentifiedServo, RetargetConfig};
    use signbot::imitation::Retarget;
    let model = Model::body("gr1t2").unwrap();
    let with = |class: &str| RetargetConfig {
        servo: Some(IdentifiedServo {
            classes: [(class.to_string(), 0.5)].into(),
            ..IdentifiedServo::default()
        }),
        ..RetargetConfig::default()
    };
    Retarget::check_body(&with("wrist"), &model).unwrap();
    let e = Retarget::check_body(&with("wirst"), &model)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("retarget.servo.classes.wirst") && e.contains("has no class `wirst`"),
        "{e}"
    );
}
