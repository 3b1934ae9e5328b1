//! Speed measurements behind `signbot bench`.
//!
//! - Physics rate: the whole body tracking a clip under PD (targets set every step, as the
//!   retargeting controller does), single-threaded, timed with the wall clock over many steps
//!   after a warm-up, several times from the clip's start: the median and the spread.
//!   Reward and bookkeeping are not included.
//! - Training: environment samples per second of PPO (rollouts on every worker, updates).
//! - Inference: tract's latency for one observation (batch 1).
//! - Closed loop: the performer playing signs with nothing to wait for (the node's fast mode).
//! - Recording: what the recorder costs the control thread per tick, inline and on its own
//!   thread as the node runs it (its slowest call is what could make a tick late), and the
//!   bag's size.

use crate::config::{PerformConfig, PpoConfig, RewardConfig, TrainConfig};
use crate::file::FileError;
use crate::imitation::{Command, Controller, Retarget};
use crate::model::Model;
use crate::motion::Clip;
use crate::perform::{Performer, Request};
use crate::sim::{Sim, SimConfig, SimError};
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Everything one `signbot bench` measured: the physics fields, then whichever of the
/// other measurements ran.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The physics rate (its fields at the top level).
    #[serde(flatten)]
    pub physics: PhysicsBench,
    /// PPO's rate, unless skipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub training: Option<TrainingBench>,
    /// tract's latency, unless skipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inference: Option<InferenceBench>,
    /// The closed loop's rate, unless skipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed_loop: Option<LoopBench>,
    /// What recording adds to a tick, unless skipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<RecordBench>,
}

/// What the untrained export is called in the inference benchmark.
pub const UNTRAINED: &str = "untrained export of the configured network";

/// The ONNX policy whose inference to time, and what it is: `file` (by default
/// `<signs>/yes/policy.onnx`) when it is a file, else a fresh untrained export of the `ppo`
/// network, so that a checkout without trained policies times the same architecture.
pub fn inference_model(
    file: Option<&Path>,
    signs: &Path,
    model: &Model,
    ppo: &PpoConfig,
) -> Result<(Vec<u8>, String), crate::file::FileError> {
    let file = file.map_or_else(
        || signs.join("yes").join(crate::policy::ONNX_FILE),
        Path::to_path_buf,
    );
    if file.is_file() {
        let bytes = crate::file::read_bytes(&file)?;
        return Ok((bytes, file.display().to_string()));
    }
    let n = model.ndofs();
    let mut rng = crate::train::rng::Rng::new(0);
    let agent =
        crate::train::ppo::Agent::new(crate::imitation::env::obs_size(n, 0), n, ppo, &mut rng);
    Ok((
        crate::train::export::onnx_bytes(&agent, "bench"),
        UNTRAINED.to_string(),
    ))
}

/// Result of the physics benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct PhysicsBench {
    /// The engine measured.
    pub engine: String,
    /// Physics steps per second of wall time: the median of the timed runs.
    pub physics_steps_per_s: f64,
    /// Each timed run's rate, in order.
    pub physics_steps_per_s_runs: Vec<f64>,
    /// (fastest − slowest) / median of the runs.
    pub spread: f64,
    /// Mean wall time of one step in the median run (µs).
    pub step_us: f64,
    /// Steps per timed run.
    pub steps: usize,
    /// The CPU the runs were pinned to, if they were.
    pub pinned_cpu: Option<usize>,
    /// Degrees of freedom simulated.
    pub dofs: usize,
    /// Rigid bodies in the multibody (fixed links merged).
    pub bodies: usize,
    /// Solver substeps per physics step.
    pub substeps: usize,
    /// Physics rate of the simulation (Hz).
    pub physics_hz: f64,
    /// Real-time factor: simulated seconds per wall second.
    pub real_time_factor: f64,
    /// The clip tracked.
    pub clip: String,
    /// Mean |q − q*| over the joints, every 50th timed step (rad): how closely the body
    /// tracks, so that engines can be seen to do the same work.
    pub mean_tracking_error_rad: f64,
}

/// Times `steps` physics steps of `model` tracking `clip`, `repeats` times (at least once)
/// from the clip's start after one warm-up; `pinned_cpu` is only reported.
pub fn physics(
    model: &Arc<Model>,
    config: &SimConfig,
    clip: &Clip,
    steps: usize,
    repeats: usize,
    pinned_cpu: Option<usize>,
) -> Result<PhysicsBench, SimError> {
    let mut sim = Sim::new(model, config)?;
    let start_of_clip = |sim: &mut Sim| -> Result<(), SimError> {
        sim.set_state(&clip.pose(0.0), &clip.velocity(0.0))?;
        sim.reset_clock();
        Ok(())
    };
    start_of_clip(&mut sim)?;
    let mut ctl = Retarget::default();
    let mut cmd = Command::zeros(model.ndofs());
    let (mut error, mut samples) = (0.0, 0usize);
    let mut run = |sim: &mut Sim, n: usize, track: bool| -> Result<(), SimError> {
        for k in 0..n {
            let t = sim.time() + sim.dt();
            ctl.command(&sim.state(), clip, t, &mut cmd)
                .expect("retargeting cannot fail");
            sim.set_targets(&cmd.positions)?;
            sim.set_target_velocities(&cmd.velocities)?;
            sim.step()?;
            if track && k % 50 == 0 {
                let q = sim.positions();
                error += q
                    .iter()
                    .zip(&cmd.positions)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>()
                    / q.len() as f64;
                samples += 1;
            }
        }
        Ok(())
    };
    run(&mut sim, steps / 10 + 1, false)?;
    let mut rates = Vec::new();
    for r in 0..repeats.max(1) {
        start_of_clip(&mut sim)?;
        let start = Instant::now();
        // The tracking error from the last run only.
        run(&mut sim, steps, r + 1 == repeats.max(1))?;
        rates.push(steps as f64 / start.elapsed().as_secs_f64());
    }
    let mut sorted = rates.clone();
    sorted.sort_by(f64::total_cmp);
    let rate = sorted[sorted.len() / 2];
    Ok(PhysicsBench {
        engine: config.engine.to_string(),
        physics_steps_per_s: rate,
        spread: (sorted[sorted.len() - 1] - sorted[0]) / rate,
        physics_steps_per_s_runs: rates,
        step_us: 1e6 / rate,
        steps,
        pinned_cpu,
        dofs: model.ndofs(),
        bodies: sim.body_count(),
        substeps: config.substeps,
        physics_hz: config.physics_hz,
        real_time_factor: rate / config.physics_hz,
        clip: clip.name.clone(),
        mean_tracking_error_rad: error / samples.max(1) as f64,
    })
}

/// Result of the training benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct TrainingBench {
    /// Environment samples per second of wall time (rollouts and updates, no evaluations).
    pub samples_per_s: f64,
    /// Samples timed.
    pub samples: u64,
    /// Worker threads.
    pub n_envs: usize,
    /// Policy and value hidden layers.
    pub net_arch: String,
}

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// Training failed.
    #[error(transparent)]
    Train(#[from] crate::train::TrainError),
    /// tract could not load or run the policy.
    #[error("ONNX: {0}")]
    Onnx(String),
    /// The performer failed.
    #[error(transparent)]
    Perform(#[from] crate::perform::PerformError),
    /// The benchmark's request was refused.
    #[error(transparent)]
    Rejected(#[from] crate::perform::Rejection),
    /// The run ended without a result.
    #[error("{0}")]
    Unfinished(&'static str),
    /// The recorder failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// A sink of the loop failed.
    #[error(transparent)]
    Part(#[from] crate::perform::run::PartError),
}

/// Times PPO on `clip` for `updates` updates of the configured size.
pub fn training(
    model: &Arc<Model>,
    sim: &SimConfig,
    reward: &RewardConfig,
    clip: &Clip,
    config: &TrainConfig,
    updates: usize,
) -> Result<TrainingBench, BenchError> {
    let per_update = (config.ppo.n_steps * config.n_envs) as u64;
    let cfg = TrainConfig {
        // The warm-up rollout plus `updates` updates, no evaluation but the last.
        total_timesteps: per_update * (updates as u64 + 1),
        eval_every: usize::MAX,
        ..config.clone()
    };
    let t = crate::train::train(model, sim, reward, clip, &cfg, |_| {})?;
    // The last curve point comes after the last evaluation: its clock holds both scorings.
    let last = t
        .curve
        .last()
        .ok_or(BenchError::Unfinished("no updates ran"))?;
    Ok(TrainingBench {
        samples_per_s: last.timesteps as f64 / (last.seconds - t.eval_seconds),
        samples: last.timesteps,
        n_envs: cfg.n_envs,
        net_arch: format!("pi {:?}, vf {:?}", cfg.ppo.net_arch.pi, cfg.ppo.net_arch.vf),
    })
}

/// Result of the inference benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct InferenceBench {
    /// The ONNX file timed, or a note that a fresh untrained export was used.
    pub model: String,
    /// Median latency of one batch-1 run in tract (µs).
    pub tract_median_us: f64,
    /// 99th percentile (µs).
    pub tract_p99_us: f64,
    /// Runs timed.
    pub runs: usize,
}

/// Times tract on the ONNX `bytes` (batch 1, `inputs` values) over `runs` runs after a warm-up.
pub fn inference(
    bytes: &[u8],
    inputs: usize,
    runs: usize,
    name: &str,
) -> Result<InferenceBench, BenchError> {
    use tract_onnx::prelude::*;
    let e = |e: TractError| BenchError::Onnx(format!("{e:#}"));
    let plan = crate::policy::tract_plan(bytes, 1, inputs).map_err(e)?;
    let x: Vec<f32> = (0..inputs)
        .map(|i| ((i * 7919) % 100) as f32 * 0.01)
        .collect();
    let input: TValue = Tensor::from_shape(&[1, inputs], &x).map_err(e)?.into();
    let mut times = Vec::with_capacity(runs);
    for k in 0..runs + runs / 10 + 1 {
        let start = Instant::now();
        let out = plan.run(tvec!(input.clone())).map_err(e)?;
        std::hint::black_box(out);
        if k > runs / 10 {
            times.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    times.sort_by(|a, b| a.total_cmp(b));
    Ok(InferenceBench {
        model: name.into(),
        tract_median_us: times[times.len() / 2],
        tract_p99_us: times[(times.len() * 99 / 100).min(times.len() - 1)],
        runs: times.len(),
    })
}

/// Result of the closed-loop benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct LoopBench {
    /// Signs performed.
    pub signs: Vec<String>,
    /// Of those, how many played through a policy.
    pub by_policy: usize,
    /// Control ticks.
    pub ticks: u64,
    /// Simulated seconds per wall second (fast mode: as fast as it goes).
    pub real_time_factor: f64,
    /// Mean wall time per tick (µs).
    pub tick_us: f64,
}

/// Performs `signs` in one request as fast as possible and times the loop.
pub fn closed_loop(
    model: &Arc<Model>,
    sim: &SimConfig,
    reward: &RewardConfig,
    perform: &PerformConfig,
    signs: &[String],
) -> Result<LoopBench, BenchError> {
    let mut p = Performer::new(model, sim, reward, perform)?;
    let req = Request {
        signs: signs.to_vec(),
        speed: 1.0,
    };
    p.request(&req)?;
    let start = Instant::now();
    let ticks = p.run_to_idle(10_000_000)?;
    let wall = start.elapsed().as_secs_f64();
    let outcome = p
        .take_finished()
        .pop()
        .ok_or(BenchError::Unfinished("the performance did not finish"))?;
    let n = ticks.len() as u64;
    Ok(LoopBench {
        signs: signs.to_vec(),
        by_policy: outcome
            .signs
            .iter()
            .filter(|s| s.controller == "policy")
            .count(),
        ticks: n,
        real_time_factor: n as f64 * p.dt() / wall,
        tick_us: wall * 1e6 / n as f64,
    })
}

/// Wall time a recorder takes from the control thread per tick (µs).
#[derive(Clone, Debug, Serialize)]
pub struct TickTimes {
    /// Median.
    pub median_us: f64,
    /// 99th percentile.
    pub p99_us: f64,
    /// Slowest tick: a chunk compressed, or a file finished.
    pub max_us: f64,
}

impl TickTimes {
    fn of(mut times: Vec<f64>) -> TickTimes {
        times.sort_by(f64::total_cmp);
        let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        TickTimes {
            median_us: at(0.5),
            p99_us: at(0.99),
            max_us: at(1.0),
        }
    }
}

/// Result of the recording benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct RecordBench {
    /// Ticks recorded.
    pub ticks: u64,
    /// The control period the recording shares (µs).
    pub period_us: f64,
    /// Recording on the control thread, as `perform --record` does (unpaced).
    pub inline: TickTimes,
    /// Handing each tick to the recorder's own thread, as the node does, paced in real time.
    pub threaded: TickTimes,
    /// The finished bag's size (bytes, every file and metadata.yaml).
    pub bytes: u64,
    /// Bag megabytes (10⁶ bytes) per second of performance.
    pub mb_per_s: f64,
}

/// Performs `signs` in one request (fast), then records its ticks twice into new bags under
/// `dir` (a new file every `split_s` seconds, as `serve --record` does): inline, then through
/// [`RecorderThread`](crate::record::RecorderThread) in real time; times what each tick costs
/// the control thread.
pub fn recording(
    model: &Arc<Model>,
    sim: &SimConfig,
    reward: &RewardConfig,
    perform: &PerformConfig,
    signs: &[String],
    dir: &Path,
    split_s: f64,
) -> Result<RecordBench, BenchError> {
    use crate::interfaces::convert::{MessageSink, TickMessages};
    use crate::perform::run::LoopStats;
    use crate::record::{Distro, Recorder, RecorderThread};
    let mut p = Performer::new(model, sim, reward, perform)?;
    p.request(&Request {
        signs: signs.to_vec(),
        speed: 1.0,
    })?;
    let records = p.run_to_idle(10_000_000)?;
    let dt = p.dt();
    let tick_messages = TickMessages::new(model, &p.plant().hardware_id(), dt);
    let stats = LoopStats {
        rate_hz: 1.0 / dt,
        ..LoopStats::default()
    };
    let stamp = |tick: u64| (tick as f64 * dt * 1e9) as u64;
    let messages: Vec<_> = records
        .iter()
        .map(|r| tick_messages.build(r, stamp(r.tick), &stats))
        .collect();
    let every = |s: f64| ((s / dt).round() as u64).max(1);
    let recorder = |name: &str| {
        Recorder::create(
            &dir.join(name),
            Distro::Jazzy,
            crate::config::NODE_NAME,
            model.urdf(),
            0,
            every(split_s),
            every(1.0),
        )
    };
    // Inline, as fast as it goes.
    let mut inline = recorder("inline")?;
    let mut times = Vec::with_capacity(records.len());
    for (r, m) in records.iter().zip(&messages) {
        let start = Instant::now();
        inline.record(r.tick, m, stamp(r.tick))?;
        times.push(start.elapsed().as_secs_f64() * 1e6);
    }
    inline.close()?;
    let inline_times = TickTimes::of(times);
    // On its thread, one tick per period.
    let mut threaded = RecorderThread::start(
        &dir.join("node"),
        Distro::Jazzy,
        split_s,
        model.urdf(),
        0,
        dt,
        1.0,
    )?;
    let mut times = Vec::with_capacity(records.len());
    let t0 = Instant::now();
    for (i, (r, m)) in records.iter().zip(&messages).enumerate() {
        let due = t0 + std::time::Duration::from_secs_f64(i as f64 * dt);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        let start = Instant::now();
        threaded.on_messages(r, m, stamp(r.tick))?;
        times.push(start.elapsed().as_secs_f64() * 1e6);
    }
    threaded.finish()?;
    let node_dir = dir.join("node");
    let bytes = std::fs::read_dir(&node_dir)
        .and_then(|d| {
            d.map(|e| e?.metadata().map(|m| m.len()))
                .sum::<std::io::Result<u64>>()
        })
        .map_err(|e| crate::record::RecordError::from(FileError::io(&node_dir, "read", e)))?;
    let n = records.len() as u64;
    Ok(RecordBench {
        ticks: n,
        period_us: dt * 1e6,
        inline: inline_times,
        threaded: TickTimes::of(times),
        bytes,
        mb_per_s: bytes as f64 / 1e6 / (n as f64 * dt),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn physics_of(clip: &str) -> PhysicsBench {
        PhysicsBench {
            engine: "articulated".into(),
            physics_steps_per_s: 1.0,
            physics_steps_per_s_runs: vec![1.0],
            spread: 0.0,
            step_us: 1.0,
            steps: 1,
            pinned_cpu: None,
            dofs: 1,
            bodies: 1,
            substeps: 1,
            physics_hz: 240.0,
            real_time_factor: 1.0,
            clip: clip.into(),
            mean_tracking_error_rad: 0.0,
        }
    }

    #[test]
    fn report_has_physics_at_the_top_and_only_what_ran() {
        let mut r = Report {
            physics: physics_of("wave"),
            training: None,
            inference: None,
            closed_loop: None,
            recording: None,
        };
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["clip"], "wave");
        assert_eq!(v["physics_hz"], 240.0);
        assert!(v.get("training").is_none() && v.get("inference").is_none());
        assert!(v.get("closed_loop").is_none());
        r.inference = Some(InferenceBench {
            model: UNTRAINED.into(),
            tract_median_us: 2.0,
            tract_p99_us: 3.0,
            runs: 10,
        });
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["inference"]["runs"], 10);
        assert!(v.get("training").is_none());
    }

    #[test]
    fn inference_model_reads_the_file_else_exports_an_untrained_network() {
        let model = std::sync::Arc::new(Model::signbot());
        let ppo = PpoConfig::default();
        let dir = std::env::temp_dir().join(format!("signbot-bench-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("yes")).unwrap();
        // No policy in the folder: the untrained export, a real ONNX model.
        let (bytes, name) = inference_model(None, &dir, &model, &ppo).unwrap();
        assert_eq!(name, UNTRAINED);
        let obs = crate::imitation::env::obs_size(model.ndofs(), 0);
        assert!(inference(&bytes, obs, 3, &name).is_ok());
        // The default file, then a given one, are read as they are.
        let default = dir.join("yes").join(crate::policy::ONNX_FILE);
        std::fs::write(&default, b"yes").unwrap();
        let (bytes, name) = inference_model(None, &dir, &model, &ppo).unwrap();
        assert_eq!(
            (bytes.as_slice(), name),
            (&b"yes"[..], default.display().to_string())
        );
        let given = dir.join("given.onnx");
        std::fs::write(&given, b"given").unwrap();
        let (bytes, _) = inference_model(Some(&given), &dir, &model, &ppo).unwrap();
        assert_eq!(bytes, b"given");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
