//! `signbot sweep`: plan a sweep into a folder with its Slurm batch script (and with
//! `--local`, run it here one run after another); `submit` hands the script to `sbatch`,
//! `status` asks `squeue` and `sacct`, `collect` writes the seeds tables.

use super::args::SignsArgs;
use super::Ctx;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use signbot::model::Model;
use signbot::motion::library;
use signbot::train::sweep::{
    self, Outcome, Plan, PlanInputs, RunStatus, Submission, SweepSpec, TaskState,
};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// The sweep file (YAML; see README, "Sweeps").
    file: Option<PathBuf>,
    /// The sweep folder (default: sweeps/<name>). Planning into a folder that holds the same
    /// sweep keeps its results, so `--local` can finish what is missing.
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Also run every unfinished run here, one after another, with the batch script.
    #[arg(long)]
    local: bool,
    #[command(flatten)]
    signs: SignsArgs,
    /// The signbot binary the batch script runs on the nodes (default: this one).
    #[arg(long)]
    signbot: Option<PathBuf>,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Submit the sweep's batch script with sbatch: every run, or with --failed only the
    /// runs that failed, were pre-empted for good, or were never submitted.
    Submit {
        /// The sweep folder.
        dir: PathBuf,
        /// Only the runs without results that are no longer queued or running.
        #[arg(long)]
        failed: bool,
    },
    /// Each run's state, from its folder and from squeue and sacct.
    Status {
        /// The sweep folder.
        dir: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Gather every finished run into table.md and table.json: a seeds table per
    /// configuration and body, and the best configuration per sign.
    Collect {
        /// The sweep folder.
        dir: PathBuf,
        /// Write the tables here (default: the sweep folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
}

impl SweepArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        match &self.command {
            Some(SweepCommand::Submit { dir, failed }) => submit(dir, *failed),
            Some(SweepCommand::Status { dir, json }) => print_status(dir, *json),
            Some(SweepCommand::Collect { dir, out, json }) => {
                collect(dir, out.as_deref().unwrap_or(dir), *json)
            }
            None => self.plan(ctx),
        }
    }

    fn plan(&self, ctx: &Ctx) -> Result<()> {
        let Some(file) = &self.file else {
            bail!("give a sweep file (`signbot sweep FILE`), or one of submit, status, collect");
        };
        let text =
            std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
        let spec = SweepSpec::from_yaml(&text, &file.display().to_string())?;
        let signs_dir = &self.signs.signs;
        let available: Vec<String> = library::list(signs_dir)
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        let body_name = |b: &str| {
            Model::body(b)
                .map(|m| m.name.clone())
                .map_err(|e| e.to_string())
        };
        let planned = sweep::plan(
            &spec,
            &PlanInputs {
                origin: file,
                base: &ctx.config,
                signs_dir,
                available: &available,
                body_name: &body_name,
            },
        )?;
        let plan = &planned.plan;
        let dir = self
            .dir
            .clone()
            .unwrap_or_else(|| PathBuf::from("sweeps").join(&plan.name));
        let signbot = match &self.signbot {
            Some(p) => std::path::absolute(p)?,
            None => std::env::current_exe().context("finding this binary")?,
        };
        sweep::write(&dir, &planned, &text, &signbot)?;
        println!(
            "sweep `{}`: {} runs ({} configuration(s) × {} body(ies) × {} sign(s) × {} seed(s)), {} samples each",
            plan.name,
            plan.runs.len(),
            plan.configs.len(),
            spec.bodies.len(),
            plan.runs.len() / (plan.configs.len() * spec.bodies.len() * plan.seeds.len()),
            plan.seeds.len(),
            plan.runs.first().map_or(0, |r| r.timesteps)
        );
        println!("  wrote {}", dir.join(sweep::SCRIPT_FILE).display());
        if self.local {
            run_local(&dir, plan)
        } else {
            println!(
                "  submit it with `signbot sweep submit {}`, or run it here with --local",
                dir.display()
            );
            Ok(())
        }
    }
}

/// Runs each unfinished run with the batch script, one after another, as Slurm would run
/// its array tasks (the same folders; logs in logs/local_K.out).
fn run_local(dir: &Path, plan: &Plan) -> Result<()> {
    let todo: Vec<_> = plan
        .runs
        .iter()
        .filter(|r| !matches!(sweep::outcome(dir, r), Outcome::Done(_)))
        .collect();
    let done = plan.runs.len() - todo.len();
    if done > 0 {
        println!("  {done} run(s) already finished");
    }
    let script = dir.join(sweep::SCRIPT_FILE);
    let mut failed = Vec::new();
    for (k, r) in todo.iter().enumerate() {
        let log = dir.join("logs").join(format!("local_{}.out", r.index));
        let out =
            std::fs::File::create(&log).with_context(|| format!("creating {}", log.display()))?;
        let started = std::time::Instant::now();
        let status = Command::new("bash")
            .arg(&script)
            .arg(r.index.to_string())
            .stdout(out.try_clone()?)
            .stderr(out)
            .status()
            .context("running bash")?;
        let secs = started.elapsed().as_secs_f64();
        match sweep::outcome(dir, r) {
            Outcome::Done(res) => println!(
                "  [{}/{}] run {} {}: policy {:.1}, retargeting {:.1} ({:.0} s)",
                k + 1,
                todo.len(),
                r.index,
                r.id,
                res.score,
                res.retarget_score,
                secs
            ),
            other => {
                let why = match other {
                    Outcome::Unreadable(e) => e,
                    _ => format!("exit {status}"),
                };
                println!(
                    "  [{}/{}] run {} {}: failed ({why}); log {}",
                    k + 1,
                    todo.len(),
                    r.index,
                    r.id,
                    log.display()
                );
                failed.push(r.index);
            }
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} run(s) failed: {} (run the sweep again with --local to retry them)",
            failed.len(),
            todo.len(),
            sweep::array_spec(&failed)
        );
    }
    println!(
        "  all {} runs finished: `signbot sweep collect {}`",
        plan.runs.len(),
        dir.display()
    );
    Ok(())
}

/// Runs a Slurm client; the error carries its stderr.
fn slurm(program: &str, args: &[String]) -> Result<String> {
    let out = Command::new(program)
        .args(args)
        .output()
        .with_context(|| format!("running {program} (is Slurm installed here?)"))?;
    if !out.status.success() {
        bail!(
            "{program} {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The array tasks' states: squeue's (queued, running, and recently ended ones) first,
/// then sacct's where accounting is on.
fn task_states(jobs: &[u64]) -> Result<Vec<TaskState>> {
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    let queue = slurm(
        "squeue",
        &["-h", "-r", "-t", "all", "--me", "-o", "%i|%T"].map(String::from),
    )?;
    let mut states: Vec<TaskState> = sweep::parse_task_states(&queue)
        .into_iter()
        .filter(|t| jobs.contains(&t.job))
        .collect();
    let ids = jobs
        .iter()
        .map(|j| j.to_string())
        .collect::<Vec<_>>()
        .join(",");
    // Without accounting (no slurmdbd) sacct fails; squeue then is all there is.
    if let Ok(acct) = slurm(
        "sacct",
        &["-n", "-P", "-X", "-j", &ids, "-o", "JobID,State"].map(String::from),
    ) {
        states.extend(sweep::parse_task_states(&acct));
    }
    Ok(states)
}

/// Each run's status, asking Slurm about every job in `submitted`.
fn run_statuses(dir: &Path, plan: &Plan, submitted: &[Submission]) -> Result<Vec<RunStatus>> {
    let jobs: Vec<u64> = submitted.iter().map(|s| s.job).collect();
    let states = task_states(&jobs)?;
    Ok(sweep::status(dir, plan, submitted, &states))
}

fn submit(dir: &Path, failed_only: bool) -> Result<()> {
    let plan = Plan::load(dir)?;
    let submitted = sweep::submissions(dir)?;
    let tasks: Vec<usize> = if failed_only {
        let statuses = run_statuses(dir, &plan, &submitted)?;
        let tasks: Vec<usize> = statuses
            .iter()
            .filter(|s| s.state == "failed" || s.state == "not submitted")
            .map(|s| s.index)
            .collect();
        if tasks.is_empty() {
            bail!("nothing to resubmit: every run is done, queued or running (`signbot sweep status {}`)", dir.display());
        }
        tasks
    } else {
        if let Some(s) = submitted.last() {
            bail!(
                "{} was already submitted (job {}); see `signbot sweep status`, and resubmit failed runs with --failed",
                dir.display(),
                s.job
            );
        }
        plan.runs.iter().map(|r| r.index).collect()
    };
    let throttle = plan.slurm.throttle();
    let script = std::path::absolute(dir.join(sweep::SCRIPT_FILE))?;
    let out = slurm(
        "sbatch",
        &[
            "--parsable".to_string(),
            format!("--array={}{throttle}", sweep::array_spec(&tasks)),
            script.display().to_string(),
        ],
    )?;
    // --parsable prints `JOBID` or `JOBID;CLUSTER`.
    let job: u64 = out
        .trim()
        .split(';')
        .next()
        .and_then(|j| j.parse().ok())
        .with_context(|| format!("sbatch printed `{}`, not a job id", out.trim()))?;
    let jobs = dir.join(sweep::JOBS_FILE);
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&jobs)
        .and_then(|mut f| f.write_all(sweep::submission_line(job, &tasks).as_bytes()))
        .with_context(|| format!("recording job {job} in {}", jobs.display()))?;
    println!(
        "submitted job {job}: {} run(s), array tasks {}",
        tasks.len(),
        sweep::array_spec(&tasks)
    );
    Ok(())
}

fn print_status(dir: &Path, json: bool) -> Result<()> {
    let plan = Plan::load(dir)?;
    let statuses = run_statuses(dir, &plan, &sweep::submissions(dir)?)?;
    let mut counts: Vec<(String, usize)> = Vec::new();
    for s in &statuses {
        match counts.iter_mut().find(|(k, _)| *k == s.state) {
            Some((_, n)) => *n += 1,
            None => counts.push((s.state.clone(), 1)),
        }
    }
    if json {
        let v = serde_json::json!({
            "name": plan.name,
            "runs": statuses,
            "counts": counts.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
        });
        println!("{v}");
        return Ok(());
    }
    let summary: Vec<String> = counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
    println!(
        "sweep `{}`: {} runs: {}",
        plan.name,
        statuses.len(),
        summary.join(", ")
    );
    for s in &statuses {
        let extra = match (&s.score, &s.detail) {
            (Some(score), _) => format!("policy {score:.1}"),
            (None, Some(d)) => d.clone(),
            _ => String::new(),
        };
        let job = s.job.map(|j| format!("job {j}")).unwrap_or_default();
        println!(
            "  {:>4} {:<32} {:<14} {:<10} {extra}",
            s.index, s.id, s.state, job
        );
    }
    if statuses.iter().any(|s| s.state == "failed") {
        println!(
            "resubmit the failed runs alone with `signbot sweep submit {} --failed`",
            dir.display()
        );
    }
    Ok(())
}

fn collect(dir: &Path, out: &Path, json: bool) -> Result<()> {
    let plan = Plan::load(dir)?;
    let c = sweep::collect(dir, &plan);
    let markdown = c.markdown();
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("table.md"), &markdown)?;
    std::fs::write(
        out.join("table.json"),
        serde_json::to_string_pretty(&c)? + "\n",
    )?;
    if json {
        println!("{}", serde_json::to_string(&c)?);
    } else {
        print!("{markdown}");
    }
    eprintln!(
        "{} of {} runs finished; wrote {} and table.json",
        c.finished,
        c.planned,
        out.join("table.md").display()
    );
    Ok(())
}
