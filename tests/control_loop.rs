//! The control loop tested the way dora-rs tests nodes: timed input in, outputs captured, no
//! network. The loop that `signbot perform` and `signbot serve` both run is driven here by a
//! mock clock and a scripted request; a capturing sink takes every tick, and the capture is
//! compared with a recorded golden file (re-record after an intended change with
//! `SIGNBOT_BLESS=1 cargo test --test control_loop`).

mod common;

use common::*;
use serde_json::{json, Value};
use signbot::config::Config;
use signbot::model::Model;
use signbot::perform::run::{run, LoopOptions, LoopStats, PartError, Script, TickSink};
use signbot::perform::{Clock, MockClock, Performer, Request, TickRecord};
use std::sync::Arc;

/// Keeps what every tick said.
#[derive(Default)]
struct Capture {
    ticks: Vec<(u64, u64, TickRecord)>,
    finished: bool,
}

impl TickSink for Capture {
    fn on_tick(&mut self, r: &TickRecord, stamp: u64, _: &LoopStats) -> Result<(), PartError> {
        self.ticks.push((r.tick, stamp, r.clone()));
        Ok(())
    }
    fn finish(&mut self) -> Result<(), PartError> {
        self.finished = true;
        Ok(())
    }
}

fn performer() -> Performer {
    let mut config = Config::default();
    // Retargeting only: the golden record is the loop's, not a network's.
    config.perform.use_policies = false;
    config.perform.signs_dir = root().join("policies");
    let model = Arc::new(Model::signbot());
    Performer::new(&model, &config.sim, &config.reward, &config.perform).unwrap()
}

/// One performance of `signs` on the mock clock: every tick captured.
fn capture(signs: &[&str]) -> (Capture, Script) {
    let mut p = performer();
    let mut clock = MockClock::new(1_700_000_000_000_000_000);
    let request = Request {
        signs: signs.iter().map(|s| s.to_string()).collect(),
        speed: 1.0,
    };
    let mut script = Script::new(60, request, 60);
    let mut sink = Capture::default();
    let options = LoopOptions {
        paced: true,
        max_ticks: Some(100_000),
    };
    run(
        &mut p,
        &mut script,
        &mut [&mut sink],
        &mut clock,
        options,
        &|| false,
    )
    .unwrap();
    // Paced on the mock clock: it waited exactly until every tick was due.
    assert_eq!(
        clock.now_ns(),
        signbot::perform::clock::tick_ns(p.ticks(), 240.0)
    );
    (sink, script)
}

fn summary(c: &Capture, script: &Script) -> Value {
    let every: Vec<Value> = c
        .ticks
        .iter()
        .filter(|(t, _, _)| t % 24 == 0)
        .map(|(t, stamp, r)| {
            json!({
                "tick": t,
                "stamp": stamp,
                "phase": format!("{:?}", r.phase),
                "sign": r.sign.as_ref().map(|s| s.1.clone()),
                "progress": r.progress,
                "reward": r.reward,
                "tracking_error": r.tracking_error,
                "command": &r.command[..12],
            })
        })
        .collect();
    let o = script.outcome().unwrap();
    json!({
        "ticks": c.ticks.len(),
        "outcome": {"success": o.success, "message": o.message, "duration": o.duration,
                    "signs": o.signs.iter().map(|s| json!({"sign": s.sign, "score": s.score, "steps": s.steps})).collect::<Vec<_>>()},
        "every_24th_tick": every,
    })
}

fn close(a: &Value, b: &Value, path: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                "{path}: {x} vs golden {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: length");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                close(p, q, &format!("{path}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: keys");
            for (k, v) in x {
                close(v, &y[k], &format!("{path}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

#[test]
fn the_loop_with_a_mock_clock_matches_its_golden_record() {
    let (c, script) = capture(&["yes", "B-O-B"]);
    assert!(c.finished, "sinks are finished when the loop ends");
    // Every tick reached the sink, in order, stamped at the epoch plus tick × 1/240 s.
    for (k, (tick, stamp, _)) in c.ticks.iter().enumerate() {
        assert_eq!(*tick, k as u64 + 1);
        assert_eq!(
            *stamp,
            1_700_000_000_000_000_000 + signbot::perform::clock::tick_ns(*tick, 240.0)
        );
    }
    let got = summary(&c, &script);
    let path = root().join("tests/golden/control_loop_yes_bob.json");
    if std::env::var_os("SIGNBOT_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
    }
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    close(&got, &golden, "capture");
    // And the run is a pure function of its inputs: once more, the same to the bit.
    let (again, script2) = capture(&["yes", "B-O-B"]);
    assert_eq!(summary(&again, &script2), got);
}

#[test]
fn a_refused_request_ends_the_script_and_the_loop() {
    let (c, script) = {
        let mut p = performer();
        let mut clock = MockClock::new(0);
        let mut script = Script::new(
            5,
            Request {
                signs: vec!["J--N".into()],
                speed: 1.0,
            },
            3,
        );
        let mut sink = Capture::default();
        let opts = LoopOptions {
            paced: false,
            max_ticks: Some(1000),
        };
        run(
            &mut p,
            &mut script,
            &mut [&mut sink],
            &mut clock,
            opts,
            &|| false,
        )
        .unwrap();
        (sink, script)
    };
    let e = script.refused().unwrap().to_string();
    assert!(e.contains("empty letter at position 2"), "{e}");
    assert!(script.outcome().is_none());
    assert_eq!(c.ticks.len(), 8, "5 before the request, 3 after");
}
