//! `signbot bench`: speed of the physics, PPO training, policy inference (tract) and the
//! closed loop, printed as it goes or as one JSON object at the end.

use super::args::SignsArgs;
use super::{load_motion, sign_clip, Ctx};
use anyhow::{bail, Result};
use clap::Args;
use signbot::bench::{self, Report};
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchArgs {
    /// Physics steps to time, per run.
    #[arg(long, default_value_t = 5000)]
    steps: usize,
    /// Timed physics runs (the median and spread are reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// CPU to pin the physics runs to (default: the first this process may use); the
    /// other benchmarks run unpinned.
    #[arg(long)]
    cpu: Option<usize>,
    /// Do not pin the physics runs.
    #[arg(long, conflicts_with = "cpu")]
    no_pin: bool,
    /// Motion to track (default: the built-in wave).
    #[arg(long)]
    motion: Option<PathBuf>,
    /// ONNX policy whose inference to time (default: <signs>/yes/policy.onnx, else a
    /// fresh untrained export of the configured network).
    #[arg(long)]
    policy: Option<PathBuf>,
    /// PPO updates to time (0: skip the training benchmark).
    #[arg(long, default_value_t = 3)]
    updates: usize,
    #[command(flatten)]
    signs: SignsArgs,
    /// Only the physics rate.
    #[arg(long)]
    physics_only: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

impl BenchArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if self.steps == 0 || self.repeats == 0 {
            bail!("--steps and --repeats must be at least 1");
        }
        let clip = load_motion(&ctx.model, self.motion.as_deref())?;
        let pin = if self.no_pin {
            None
        } else {
            Some(Pinned::to(self.cpu)?)
        };
        let cpu = pin.as_ref().map(|p| p.cpu);
        let b = bench::physics(
            &ctx.model,
            &ctx.config.sim,
            &clip,
            self.steps,
            self.repeats,
            cpu,
        )?;
        drop(pin);
        self.say(|| {
            format!(
                "physics ({}): {:.0} steps/s median of {} runs (spread {:.1}%; {:.1} µs/step, {:.1}× real time at {} Hz), {} DoF, {} bodies, {} substep(s), {} steps of `{}` per run{}",
                b.engine, b.physics_steps_per_s, b.physics_steps_per_s_runs.len(),
                100.0 * b.spread, b.step_us, b.real_time_factor, b.physics_hz,
                b.dofs, b.bodies, b.substeps, b.steps, b.clip,
                b.pinned_cpu.map_or(String::new(), |c| format!(", pinned to CPU {c}"))
            )
        });
        let mut report = Report {
            physics: b,
            training: None,
            inference: None,
            closed_loop: None,
            recording: None,
        };
        if !self.physics_only {
            self.rest(ctx, &mut report)?;
        }
        if self.json {
            // Through a JSON value, whose keys are sorted.
            println!("{}", serde_json::to_value(&report)?);
        }
        Ok(())
    }

    /// Prints a line of the text report (none with --json).
    fn say(&self, line: impl FnOnce() -> String) {
        if !self.json {
            println!("{}", line());
        }
    }

    /// Training (unless --updates 0), inference and the closed loop.
    fn rest(&self, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let (model, config, signs) = (&ctx.model, &ctx.config, &self.signs.signs);
        if self.updates > 0 {
            let yes = sign_clip(model, signs, "yes")?;
            let t = bench::training(
                model,
                &config.sim,
                &config.reward,
                &yes,
                &config.train,
                self.updates,
            )
            .map_err(anyhow::Error::msg)?;
            self.say(|| {
                format!(
                    "training: {:.0} samples/s ({} samples, {} worker(s), {})",
                    t.samples_per_s, t.samples, t.n_envs, t.net_arch
                )
            });
            report.training = Some(t);
        }
        let (bytes, name) =
            bench::inference_model(self.policy.as_deref(), signs, model, &config.train.ppo)?;
        let obs = signbot::imitation::env::obs_size(model.ndofs(), 0);
        let i = bench::inference(&bytes, obs, 2000, &name).map_err(anyhow::Error::msg)?;
        self.say(|| {
            format!(
                "inference (tract, batch 1): median {:.1} µs, p99 {:.1} µs over {} runs of {}",
                i.tract_median_us, i.tract_p99_us, i.runs, i.model
            )
        });
        report.inference = Some(i);
        let five: Vec<String> = signbot::motion::library::PAPER_SIGNS
            .iter()
            .map(|n| n.to_string())
            .collect();
        let mut perform = config.perform.clone();
        perform.signs_dir = signs.clone();
        let l = bench::closed_loop(model, &config.sim, &config.reward, &perform, &five)
            .map_err(anyhow::Error::msg)?;
        self.say(|| {
            format!(
                "closed loop (fast mode): {:.1}× real time ({:.1} µs/tick, {} ticks, {} of {} signs by policy)",
                l.real_time_factor, l.tick_us, l.ticks, l.by_policy, l.signs.len()
            )
        });
        report.closed_loop = Some(l);
        let bag = std::env::temp_dir().join(format!("signbot-bench-bag-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&bag);
        let r = bench::recording(
            model,
            &config.sim,
            &config.reward,
            &perform,
            &five,
            &bag,
            10.0,
        );
        let _ = std::fs::remove_dir_all(&bag);
        let r = r.map_err(anyhow::Error::msg)?;
        self.say(|| {
            let t = |t: &bench::TickTimes| {
                format!(
                    "median {:.1} µs/tick, p99 {:.1} µs, slowest {:.0} µs",
                    t.median_us, t.p99_us, t.max_us
                )
            };
            format!(
                "recording: inline {}; on its thread (the node) {}; period {:.0} µs; bag {:.2} MB/s of performance ({} bytes, {} ticks)",
                t(&r.inline), t(&r.threaded), r.period_us, r.mb_per_s, r.bytes, r.ticks
            )
        });
        report.recording = Some(r);
        Ok(())
    }
}

/// The calling thread pinned to one CPU until dropped (then its previous CPU set is back).
struct Pinned {
    cpu: usize,
    before: libc::cpu_set_t,
}

impl Pinned {
    /// Pins to `cpu`, or to the first CPU this process may run on.
    fn to(cpu: Option<usize>) -> Result<Pinned> {
        let size = std::mem::size_of::<libc::cpu_set_t>();
        // SAFETY: cpu_set_t is plain data; the calls get its true size and a valid pointer.
        unsafe {
            let mut before: libc::cpu_set_t = std::mem::zeroed();
            if libc::sched_getaffinity(0, size, &mut before) != 0 {
                bail!("sched_getaffinity: {}", std::io::Error::last_os_error());
            }
            let allowed: Vec<usize> = (0..libc::CPU_SETSIZE as usize)
                .filter(|&c| libc::CPU_ISSET(c, &before))
                .collect();
            let cpu = match cpu {
                Some(c) if allowed.contains(&c) => c,
                Some(c) => bail!("--cpu {c}: this process may run on CPUs {allowed:?} only"),
                None => *allowed
                    .first()
                    .ok_or_else(|| anyhow::anyhow!("no CPU in this process's affinity mask"))?,
            };
            let mut one: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu, &mut one);
            if libc::sched_setaffinity(0, size, &one) != 0 {
                bail!("pinning to CPU {cpu}: {}", std::io::Error::last_os_error());
            }
            Ok(Pinned { cpu, before })
        }
    }
}

impl Drop for Pinned {
    fn drop(&mut self) {
        let size = std::mem::size_of::<libc::cpu_set_t>();
        // SAFETY: as in `to`; the mask is the one read there.
        unsafe {
            libc::sched_setaffinity(0, size, &self.before);
        }
    }
}
