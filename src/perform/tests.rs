use super::*;
use crate::imitation::Reference;

fn performer() -> Performer {
    let m = std::sync::Arc::new(Model::signbot());
    Performer::new(
        &m,
        &SimConfig::default(),
        &RewardConfig::default(),
        &PerformConfig::default(),
    )
    .unwrap()
}

fn request(signs: &[&str], speed: f64) -> Request {
    Request {
        signs: signs.iter().map(|s| s.to_string()).collect(),
        speed,
    }
}

#[test]
fn holds_the_idle_pose_between_requests() {
    let mut p = performer();
    let idle = rest_pose(p.model());
    for _ in 0..120 {
        let r = p.tick().unwrap();
        assert_eq!(r.phase, Phase::Idle);
        assert!(r.tracking_error < 0.02, "{}", r.tracking_error);
    }
    let r = p.tick().unwrap();
    for (a, b) in r.position.iter().zip(&idle) {
        assert!((a - b).abs() < 0.02);
    }
}

#[test]
fn performs_a_sign_blending_in_and_out() {
    let mut p = performer();
    for _ in 0..10 {
        p.tick().unwrap();
    }
    let id = p.request(&request(&["yes"], 1.0)).unwrap();
    let records = p.run_to_idle(10_000).unwrap();
    let phases: Vec<&Phase> = records.iter().map(|r| &r.phase).collect();
    let first_sign = phases.iter().position(|p| **p == Phase::Signing).unwrap();
    let last_sign = phases.iter().rposition(|p| **p == Phase::Signing).unwrap();
    assert!(phases[..first_sign].iter().all(|p| **p == Phase::Blending));
    assert!(phases[last_sign + 1..records.len() - 1]
        .iter()
        .all(|p| **p == Phase::Returning));
    let done = p.take_finished();
    assert_eq!(done.len(), 1);
    let o = &done[0];
    assert!(o.success && o.id == id, "{o:?}");
    assert_eq!(o.signs.len(), 1);
    assert_eq!(o.signs[0].sign, "yes");
    assert!(o.signs[0].mean_reward > 0.95, "{:?}", o.signs[0]);
    assert_eq!(o.signs[0].steps, (last_sign - first_sign + 1) as u64);
    // The sign plays once at its authored length.
    let (clip, _) =
        crate::motion::library::clip(std::path::Path::new("policies"), "yes", p.model()).unwrap();
    let played = o.signs[0].steps as f64 * p.dt();
    assert!(
        (played - clip.duration()).abs() < 2.0 * p.dt(),
        "{played} vs {}",
        clip.duration()
    );
    assert!(!p.busy());
}

#[test]
fn commands_never_jump() {
    let mut p = performer();
    // FATHER and SNOW start and end at rest, so the blends around them barely move; the B
    // between them (a held handshape, hand up) makes two blends that do.
    p.request(&request(&["father", "fs-b", "snow"], 1.0))
        .unwrap();
    let mut prev = rest_pose(p.model());
    let records = p.run_to_idle(20_000).unwrap();
    let dt = p.dt();
    let half = PerformConfig::default().blend_speed_fraction;
    assert_eq!(half, 0.5, "the default blend speed is half the limit");
    // The fastest commanded velocity as a share of its joint's limit, in blends and in signs.
    let (mut blends, mut signs) = ((0.0f64, String::new()), (0.0f64, String::new()));
    for r in &records {
        for (i, d) in p.model().dofs().iter().enumerate() {
            let step = (r.command[i] - prev[i]).abs();
            assert!(
                step <= d.velocity * dt + 1e-9,
                "{} jumps {step} at tick {}",
                d.name,
                r.tick
            );
            let share = r.command_velocity[i].abs() / d.velocity;
            let fastest = match r.phase {
                Phase::Blending | Phase::Returning => {
                    // A blend's position steps keep to its velocity too.
                    assert!(
                        step <= half * d.velocity * dt + 1e-9,
                        "{} steps {step} in a blend at tick {}",
                        d.name,
                        r.tick
                    );
                    &mut blends
                }
                Phase::Signing => &mut signs,
                Phase::Idle | Phase::Fault => continue,
            };
            if share > fastest.0 {
                *fastest = (share, format!("{} at tick {}", d.name, r.tick));
            }
        }
        prev.clone_from(&r.command);
    }
    // Blends keep to half the velocity limit; the signs themselves are slower still.
    // Measured: blends peak at 0.49999 of the limit (right elbow, into and out of B), the
    // signs at 0.486 (FATHER's right elbow). The blends' bound is their design (the blend is
    // long enough); the signs' is what these clips do at speed 1, nothing enforces it.
    assert!(
        blends.0 > 0.45 && blends.0 <= half + 1e-9,
        "blends peak at {blends:?} of the limit"
    );
    assert!(
        signs.0 < half,
        "a sign at {signs:?} of the limit, blends at {blends:?}"
    );
    let o = &p.take_finished()[0];
    let names: Vec<&str> = o.signs.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["father", "fs-b", "snow"]);
}

#[test]
fn bad_requests_are_refused_and_nothing_changes() {
    let mut p = performer();
    let many: Vec<String> = (0..10_000).map(|_| "yes".to_string()).collect();
    let cases: Vec<(Request, &str)> = vec![
        (request(&[], 1.0), "names no signs"),
        (
            Request {
                signs: many,
                speed: 1.0,
            },
            "10000 signs requested",
        ),
        (request(&["yes"], 0.0), "speed 0"),
        (request(&["yes"], -1.0), "speed -1"),
        (request(&["yes"], f64::NAN), "speed NaN"),
        (request(&["yes"], 50.0), "speed 50"),
        (
            request(&["yes", "nosuchsign"], 1.0),
            "sign 2 (`nosuchsign`): no sign",
        ),
        (
            request(&["../etc/passwd"], 1.0),
            "sign 1 (`../etc/passwd`): `../etc/passwd` is not a sign name",
        ),
    ];
    for (req, expect) in cases {
        let e = p.request(&req).unwrap_err().to_string();
        assert!(e.contains(expect), "{e} / {expect}");
        assert!(!p.busy());
    }
    p.request(&request(&["yes"], 1.0)).unwrap();
    p.tick().unwrap();
    let e = p.request(&request(&["snow"], 1.0)).unwrap_err();
    assert!(matches!(e, Rejection::Busy { id: 1, .. }), "{e}");
    assert!(e.to_string().contains("busy"));
}

#[test]
fn stop_returns_to_idle_and_reports_what_was_done() {
    let mut p = performer();
    p.request(&request(&["father", "mother"], 1.0)).unwrap();
    loop {
        let r = p.tick().unwrap();
        if r.phase == Phase::Signing && r.sign.as_ref().map(|s| s.0) == Some(0) && r.progress > 0.3
        {
            break;
        }
    }
    assert!(p.stop());
    let records = p.run_to_idle(10_000).unwrap();
    assert!(records
        .iter()
        .all(|r| r.phase == Phase::Returning || r.phase == Phase::Idle));
    let o = &p.take_finished()[0];
    assert!(
        !o.success && o.message.contains("stopped after 1 of 2"),
        "{o:?}"
    );
    let idle = rest_pose(p.model());
    let last = records.last().unwrap();
    for (a, b) in last.command.iter().zip(&idle) {
        assert!((a - b).abs() < 1e-9, "back at the idle targets");
    }
    assert!(!p.stop(), "nothing left to stop");
}

struct Broken;
impl Controller for Broken {
    fn name(&self) -> &str {
        "broken"
    }
    fn command(
        &mut self,
        _: &crate::imitation::State,
        r: &dyn Reference,
        t: f64,
        out: &mut Command,
    ) -> Result<(), crate::imitation::ControlError> {
        r.pose_into(t, &mut out.positions);
        out.positions[7] = f64::NAN;
        Ok(())
    }
}

#[test]
fn a_bad_controller_output_holds_the_pose_and_fails_the_request() {
    let mut p = performer();
    for _ in 0..5 {
        p.tick().unwrap();
    }
    p.set_controller(Box::new(Broken));
    p.request(&request(&["yes"], 1.0)).unwrap();
    let r = p.tick().unwrap();
    assert!(
        r.fault.as_deref().unwrap().contains("not a number"),
        "{:?}",
        r.fault
    );
    let o = &p.take_finished()[0];
    assert!(!o.success && o.message.starts_with("fault"), "{o:?}");
    let held = r.command.clone();
    for _ in 0..50 {
        let r = p.tick().unwrap();
        assert_eq!(r.phase, Phase::Fault);
        assert_eq!(r.command, held, "holds the pose");
    }
    // Stop clears the fault and walks home with a working controller.
    p.set_controller(Box::new(Retarget::default()));
    assert!(p.stop());
    let last = p.run_to_idle(5_000).unwrap().pop().unwrap();
    assert_eq!(last.phase, Phase::Idle);
    assert!(last.fault.is_none());
    for (a, b) in last.command.iter().zip(&rest_pose(p.model())) {
        assert!((a - b).abs() < 1e-9, "home is the idle targets: {a} vs {b}");
    }
}

#[test]
fn speed_scales_the_sign() {
    let steps = |speed: f64| {
        let mut p = performer();
        p.request(&request(&["yes"], speed)).unwrap();
        p.run_to_idle(20_000).unwrap();
        p.take_finished()[0].signs[0].steps as f64
    };
    let (one, two) = (steps(1.0), steps(2.0));
    assert!((one / two - 2.0).abs() < 0.02, "{one} vs {two}");
}

#[test]
fn a_performance_replays_exactly() {
    let run = || {
        let mut p = performer();
        for _ in 0..7 {
            p.tick().unwrap();
        }
        p.request(&request(&["mother"], 1.5)).unwrap();
        p.run_to_idle(20_000)
            .unwrap()
            .into_iter()
            .map(|r| r.position)
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_spelled_word_plays_its_letters_in_order_at_the_spelling_rate() {
    let mut p = performer();
    let rate = PerformConfig::default().fingerspelling_rate;
    let idle = rest_pose(p.model());
    let id = p.request(&request(&["J-O-H-N", "fs-AB"], 1.0)).unwrap();
    let mut letters_seen: Vec<String> = Vec::new();
    // Each tick's phase, and how far (rad, the farthest joint) its reference is from idle.
    let mut ticks: Vec<(Phase, f64)> = Vec::new();
    while p.busy() {
        let r = p.tick().unwrap();
        if let Some((_, name)) = &r.sign {
            if letters_seen.last() != Some(name) {
                letters_seen.push(name.clone());
            }
        }
        let away = r
            .reference
            .iter()
            .zip(&idle)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        ticks.push((r.phase, away));
    }
    assert_eq!(
        letters_seen,
        ["fs-j", "fs-o", "fs-h", "fs-n", "fs-a", "fs-b"]
    );
    let o = p.take_finished().pop().unwrap();
    assert!(o.success && o.id == id, "{o:?}");
    let names: Vec<&str> = o.signs.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["fs-j", "fs-o", "fs-h", "fs-n", "fs-a", "fs-b"]);
    assert!(o.signs.iter().all(|s| s.controller == "retarget"));
    // Static letters take their share of a letter's time: (1 - transition) / rate, here
    // 0.26 s = 62.4 ticks (measured: 62 ticks, N 63), within two ticks.
    let transition = PerformConfig::default().fingerspelling_transition;
    let share = (1.0 - transition) / rate;
    for s in &o.signs[1..] {
        let t = s.steps as f64 * p.dt();
        assert!(
            (t - share).abs() <= 2.0 * p.dt(),
            "{}: {t} s, share {share} s",
            s.sign
        );
    }
    // J moves too fast for the spelling rate: it is slowed to its joints' limits, not cut.
    // Played in full at the speed that takes its fastest joint to its limit, it lasts its
    // recorded 0.76 s times its fastest joint's speed over that joint's limit: 0.935 s
    // (measured: 224 ticks, 0.933 s).
    let (clip, _) =
        crate::motion::library::clip(std::path::Path::new("policies"), "fs-j", p.model()).unwrap();
    let mut over = 0.0f64;
    for w in clip.frames.windows(2) {
        for ((a, b), d) in w[0].iter().zip(&w[1]).zip(p.model().dofs()) {
            over = over.max((b - a).abs() * clip.fps / d.velocity);
        }
    }
    let at_limit = clip.duration() * over;
    let j = o.signs[0].steps as f64 * p.dt();
    assert!(
        at_limit > 2.0 * share,
        "J fits the spelling rate: {at_limit} s"
    );
    assert!(
        (j - at_limit).abs() <= 2.0 * p.dt(),
        "J took {j} s, {at_limit} s at its joints' limits"
    );
    // Between letters of a word the body does not return to idle; between words it blends.
    // From the first letter to the last, phases are signs and blends, and the hand stays up:
    // some joint at least 1 rad from idle (measured: at least 1.49 rad, J into O).
    let (first, last) = (
        ticks.iter().position(|t| t.0 == Phase::Signing).unwrap(),
        ticks.iter().rposition(|t| t.0 == Phase::Signing).unwrap(),
    );
    for (k, (phase, away)) in ticks[first..=last].iter().enumerate() {
        assert!(
            matches!(phase, Phase::Signing | Phase::Blending),
            "tick {}: {phase:?}",
            first + k
        );
        assert!(*away > 1.0, "tick {}: {away} rad from idle", first + k);
    }
    // Six letters in two words: five moves between them, the one between the words a blend
    // of at least the blend time (measured: 96 ticks, 0.4 s).
    let mut moves: Vec<usize> = Vec::new();
    for w in ticks[first..=last].windows(2) {
        match (&w[0].0, &w[1].0) {
            (Phase::Signing, Phase::Blending) => moves.push(1),
            (Phase::Blending, Phase::Blending) => *moves.last_mut().unwrap() += 1,
            _ => {}
        }
    }
    assert_eq!(moves.len(), 5, "{moves:?}");
    let blend_time = PerformConfig::default().blend_time;
    assert!(
        moves[3] as f64 * p.dt() >= blend_time - 1e-9,
        "N to A: {} ticks",
        moves[3]
    );
    // Every letter tracks its reference closely.
    for s in &o.signs {
        assert!(s.mean_reward > 0.95, "{s:?}");
    }
}

#[test]
fn the_spelling_rate_sets_the_letter_time() {
    let time_of_o = |rate: f64| {
        let config = PerformConfig {
            fingerspelling_rate: rate,
            ..PerformConfig::default()
        };
        let m = std::sync::Arc::new(Model::signbot());
        let mut p =
            Performer::new(&m, &SimConfig::default(), &RewardConfig::default(), &config).unwrap();
        p.request(&request(&["B-O-B"], 1.0)).unwrap();
        while p.busy() {
            p.tick().unwrap();
        }
        let o = p.take_finished().pop().unwrap();
        o.signs[1].steps as f64 * p.dt()
    };
    let (slow, fast) = (time_of_o(2.0), time_of_o(3.0));
    assert!(
        (slow / fast - 1.5).abs() < 0.05,
        "{slow} s at 2/s, {fast} s at 3/s"
    );
}

#[test]
fn malformed_spellings_are_refused_by_token() {
    let mut p = performer();
    for (signs, says) in [
        (vec!["J--N"], "sign 1 (`J--N`): empty letter at position 2"),
        (vec!["fs-a", "fs-"], "sign 2 (`fs-`): nothing to spell"),
        (vec!["J-3"], "`3` at position 2 is not a capital letter"),
    ] {
        let e = p.request(&request(&signs, 1.0)).unwrap_err().to_string();
        assert!(e.contains(says), "{signs:?}: {e}");
        assert!(!p.busy());
    }
    // A word counts its letters against the request limit.
    let long = "A-".repeat(70) + "A";
    let e = p.request(&request(&[long.as_str()], 1.0)).unwrap_err();
    assert!(matches!(e, Rejection::TooMany { count: 71, .. }), "{e}");
}
