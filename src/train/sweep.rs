//! Sweeps: many training runs (configurations × bodies × signs × seeds) planned into one
//! folder, run as one Slurm job array (or one after another on this machine), and gathered
//! into seeds tables.
//!
//! A sweep folder holds everything a run needs and everything it produced:
//!
//! ```text
//! sweep.yaml          the sweep file as given
//! plan.json           the runs, numbered: run K is Slurm array task K
//! configs/cNN.yaml    one full parameters file per configuration
//! sweep.sbatch        the batch script: task K runs one `signbot train` for run K
//! jobs.tsv            every submission: job id, the tasks it asked for
//! runs/<id>/          `signbot train --out`: policy.onnx, policy.yaml (its results), curves
//! logs/               one log per task
//! ```
//!
//! This module plans, writes the script, reads Slurm's answers (`squeue`, `sacct` text) and
//! collects results; the binary runs the processes. A run is finished when its folder's
//! `policy.yaml` holds results for the run's sign, body and seed; each planned run is read
//! once, so a task that ran twice counts once.

use super::rng::Rng;
use super::seeds::{SeedRow, SeedTable};
use super::EVAL_STEPS;
use crate::config::{Config, ConfigError};
use crate::file::FileError;
use crate::policy::contract::{Contract, Results, CONTRACT_FILE};
use serde::{Deserialize, Serialize};
use serde_json::Value as Json;
use serde_yaml::Value as Yaml;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The sweep file's copy in a sweep folder.
pub const SWEEP_FILE: &str = "sweep.yaml";
/// The numbered runs.
pub const PLAN_FILE: &str = "plan.json";
/// The Slurm batch script.
pub const SCRIPT_FILE: &str = "sweep.sbatch";
/// Submissions, one line each: job id, then the tasks asked for.
pub const JOBS_FILE: &str = "jobs.tsv";

/// Why a sweep cannot be planned, read or collected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// A file could not be read, written or parsed (with line and column).
    #[error(transparent)]
    File(#[from] FileError),
    /// The base parameters file is bad.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A field of the sweep file is wrong.
    #[error("{origin}: {field}: {problem}")]
    Invalid {
        /// The sweep file.
        origin: String,
        /// The field, e.g. `grid.train.ppo.learning_rate`.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// A configuration the sweep makes is out of range.
    #[error("{origin}: configuration c{index:02} ({values}): {problem}")]
    BadConfig {
        /// The sweep file.
        origin: String,
        /// The configuration's number.
        index: usize,
        /// Its varied values.
        values: String,
        /// The setting and why.
        problem: String,
    },
    /// The folder already holds a different sweep.
    #[error("{dir} already holds a different sweep ({why}); choose another folder")]
    Different {
        /// The folder.
        dir: PathBuf,
        /// The first difference.
        why: String,
    },
}

fn invalid(origin: &str, field: &str, problem: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        origin: origin.into(),
        field: field.into(),
        problem: problem.into(),
    }
}

/// Which signs: `all` (every sign of the library) or a list.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Signs {
    /// `all`.
    Word(String),
    /// Names.
    List(Vec<String>),
}

/// Which seeds: a count (seeds 0..N) or a list.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    /// Seeds 0..N.
    Count(u64),
    /// These seeds.
    List(Vec<u64>),
}

impl Default for Seeds {
    fn default() -> Self {
        Seeds::Count(1)
    }
}

/// A range random configurations draw one setting from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Lowest value.
    pub min: f64,
    /// Highest value.
    pub max: f64,
    /// Draw uniformly in log space (learning rates, reward scales).
    #[serde(default)]
    pub log: bool,
}

/// Random configurations: `samples` draws of every range, seeded.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    /// How many configurations to draw.
    pub samples: usize,
    /// The draw's seed (not the training seeds).
    #[serde(default)]
    pub seed: u64,
    /// Setting (dotted, as in the parameters file under `ros__parameters`) → range.
    pub ranges: BTreeMap<String, Range>,
}

/// What the batch script asks Slurm for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlurmSpec {
    /// `--job-name` (default: signbot-<sweep name>).
    pub job_name: Option<String>,
    /// `--partition` (default: the cluster's default partition).
    pub partition: Option<String>,
    /// `--time` per task (Slurm's format: minutes, HH:MM:SS or D-HH:MM:SS).
    pub time: String,
    /// `--cpus-per-task` (default: the configuration's `train.n_envs`, one core per worker).
    pub cpus_per_task: Option<usize>,
    /// `--mem` per task.
    pub mem: String,
    /// At most this many tasks at once (`--array=…%N`).
    pub max_parallel: Option<usize>,
    /// More `#SBATCH` options, written as given (e.g. `--account=lab`).
    pub extra: Vec<String>,
}

impl SlurmSpec {
    /// The `%N` that ends an `--array` spec, if tasks are throttled.
    pub fn throttle(&self) -> String {
        self.max_parallel
            .map(|m| format!("%{m}"))
            .unwrap_or_default()
    }
}

impl Default for SlurmSpec {
    fn default() -> Self {
        SlurmSpec {
            job_name: None,
            partition: None,
            time: "01:00:00".into(),
            cpus_per_task: None,
            mem: "4G".into(),
            max_parallel: None,
            extra: Vec::new(),
        }
    }
}

/// A sweep file (YAML).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The sweep's name (default: the file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Signs to train: names, or `all`.
    pub signs: Signs,
    /// Bodies (built-in names or body description files; default: signbot).
    #[serde(default = "default_bodies")]
    pub bodies: Vec<String>,
    /// Training seeds.
    #[serde(default)]
    pub seeds: Seeds,
    /// Samples per run (default: the configuration's `train.total_timesteps`).
    #[serde(default)]
    pub timesteps: Option<u64>,
    /// Base parameters file, relative to the sweep file (default: the built-in settings).
    #[serde(default)]
    pub config: Option<PathBuf>,
    /// Setting → values; every combination is a configuration.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<Yaml>>,
    /// Random configurations, each combined with every grid point.
    #[serde(default)]
    pub random: Option<RandomSpec>,
    /// The batch script's resources.
    #[serde(default)]
    pub slurm: SlurmSpec,
}

fn default_bodies() -> Vec<String> {
    vec!["signbot".into()]
}

impl SweepSpec {
    /// Parses a sweep file's text; `origin` names it in errors.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self, SweepError> {
        Ok(crate::file::parse_yaml(text, origin)?)
    }
}

/// One configuration: the settings it changes from the base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variant {
    /// Its number (`cNN`).
    pub index: usize,
    /// Setting → value, in setting order.
    pub values: BTreeMap<String, Json>,
}

/// `key = value, …`, or `base` when nothing is varied.
fn describe_values(values: &BTreeMap<String, Json>) -> String {
    if values.is_empty() {
        return "base".into();
    }
    values
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Variant {
    /// `key = value, …`, or `base` when nothing is varied.
    pub fn describe(&self) -> String {
        describe_values(&self.values)
    }

    /// The configuration's parameters file in a sweep folder.
    pub fn file(&self) -> String {
        format!("configs/c{:02}.yaml", self.index)
    }
}

/// One training run: Slurm array task `index`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Its number, also its array task id.
    pub index: usize,
    /// Its folder under `runs/`.
    pub id: String,
    /// The sign.
    pub sign: String,
    /// The body as given (`--body`).
    pub body: String,
    /// The body's name (as policy.yaml records it).
    pub body_name: String,
    /// The training seed.
    pub seed: u64,
    /// The configuration.
    pub config: usize,
    /// Samples to train for.
    pub timesteps: u64,
}

/// Every run of a sweep, numbered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The sweep's name.
    pub name: String,
    /// The signs folder runs read signs from (absolute).
    pub signs_dir: PathBuf,
    /// The configurations.
    pub configs: Vec<Variant>,
    /// Seeds per (configuration, body, sign).
    pub seeds: Vec<u64>,
    /// The runs, configuration by configuration, then body, sign, seed.
    pub runs: Vec<Run>,
    /// The batch script's resources.
    pub slurm: SlurmSpec,
}

/// A planned sweep: the plan and the parameters file of each configuration.
pub struct Planned {
    /// The runs.
    pub plan: Plan,
    /// One full configuration per variant, in order.
    pub configs: Vec<Config>,
}

/// Sets the dotted setting `key` (e.g. `train.ppo.learning_rate`) of `config` to `value`;
/// the error says which part of the key is unknown or why the value does not fit.
pub fn set_value(config: &Config, key: &str, value: &Yaml) -> Result<Config, String> {
    let mut root = serde_yaml::to_value(config).expect("configs serialise");
    let mut node = &mut root;
    let mut path = String::new();
    for part in key.split('.') {
        let Some(map) = node.as_mapping_mut() else {
            return Err(format!("`{path}` is a value, not a section"));
        };
        let k = Yaml::String(part.into());
        if !map.contains_key(&k) {
            let known: Vec<String> = map
                .keys()
                .filter_map(|k| k.as_str().map(str::to_owned))
                .collect();
            let within = if path.is_empty() {
                "the parameters".to_string()
            } else {
                format!("`{path}`")
            };
            return Err(format!(
                "no setting `{part}` in {within} (it has: {})",
                known.join(", ")
            ));
        }
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(part);
        node = map.get_mut(&k).expect("checked above");
    }
    if node.is_mapping() {
        return Err(format!("`{key}` is a section; vary one of its settings"));
    }
    *node = value.clone();
    serde_yaml::from_value(root).map_err(|e| format!("value {}: {e}", yaml_text(value)))
}

fn yaml_text(v: &Yaml) -> String {
    serde_yaml::to_string(v)
        .map(|s| s.trim_end().to_owned())
        .unwrap_or_default()
}

/// Every grid point: one (setting → value) list per combination, the first setting varying
/// slowest.
fn grid_points(grid: &BTreeMap<String, Vec<Yaml>>) -> Vec<Vec<(String, Yaml)>> {
    let mut points = vec![Vec::new()];
    for (key, values) in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

/// `samples` seeded draws of every range.
fn random_points(r: &RandomSpec) -> Vec<Vec<(String, Yaml)>> {
    let mut rng = Rng::new(r.seed);
    (0..r.samples)
        .map(|_| {
            r.ranges
                .iter()
                .map(|(k, range)| {
                    let u = rng.uniform();
                    let v = if range.log {
                        (range.min.ln() + u * (range.max.ln() - range.min.ln())).exp()
                    } else {
                        range.min + u * (range.max - range.min)
                    };
                    (k.clone(), Yaml::from(v))
                })
                .collect()
        })
        .collect()
}

/// Everything [`plan`] needs from outside the sweep file.
pub struct PlanInputs<'a> {
    /// Where the sweep file came from (names it in errors; a relative `config:` is resolved
    /// against its folder).
    pub origin: &'a Path,
    /// The base configuration when the sweep names none.
    pub base: &'a Config,
    /// The signs folder (made absolute in the plan).
    pub signs_dir: &'a Path,
    /// Every sign name available (for `all` and to check names).
    pub available: &'a [String],
    /// The name a body spec loads as, or why it does not load.
    pub body_name: &'a dyn Fn(&str) -> Result<String, String>,
}

/// Plans a sweep: checks every field and every configuration it makes, and numbers the runs.
pub fn plan(spec: &SweepSpec, inputs: &PlanInputs) -> Result<Planned, SweepError> {
    let origin = inputs.origin.display().to_string();
    let o = origin.as_str();
    let name = match &spec.name {
        Some(n) => n.clone(),
        None => inputs
            .origin
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sweep".into()),
    };
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
    {
        return Err(invalid(
            o,
            "name",
            format!("`{name}`: use letters, digits, `-`, `_` and `.`"),
        ));
    }
    let signs: Vec<String> = match &spec.signs {
        Signs::Word(w) if w == "all" => inputs.available.to_vec(),
        Signs::Word(w) => vec![w.clone()],
        Signs::List(l) => l.clone(),
    };
    if signs.is_empty() {
        return Err(invalid(o, "signs", "no signs"));
    }
    for s in &signs {
        if !inputs.available.contains(s) {
            return Err(invalid(
                o,
                "signs",
                format!(
                    "no sign `{s}` in {} or built in (`signbot sign list`)",
                    inputs.signs_dir.display()
                ),
            ));
        }
    }
    if spec.bodies.is_empty() {
        return Err(invalid(o, "bodies", "no bodies"));
    }
    let mut bodies = Vec::new();
    for b in &spec.bodies {
        let n = (inputs.body_name)(b).map_err(|e| invalid(o, "bodies", format!("`{b}`: {e}")))?;
        bodies.push((b.clone(), n));
    }
    let seeds: Vec<u64> = match &spec.seeds {
        Seeds::Count(n) => (0..*n).collect(),
        Seeds::List(l) => l.clone(),
    };
    if seeds.is_empty() {
        return Err(invalid(o, "seeds", "no seeds"));
    }
    let mut sorted = seeds.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != seeds.len() {
        return Err(invalid(o, "seeds", "a seed is listed twice"));
    }
    let base = match &spec.config {
        Some(p) => {
            let path = inputs.origin.parent().unwrap_or(Path::new(".")).join(p);
            Config::load(&path)?
        }
        None => inputs.base.clone(),
    };
    if let Some(r) = &spec.random {
        if r.samples == 0 {
            return Err(invalid(o, "random.samples", "must be at least 1"));
        }
        if r.ranges.is_empty() {
            return Err(invalid(o, "random.ranges", "no ranges"));
        }
        for (k, range) in &r.ranges {
            let ok = range.min.is_finite()
                && range.max.is_finite()
                && range.min <= range.max
                && (!range.log || range.min > 0.0);
            if !ok {
                return Err(invalid(
                    o,
                    &format!("random.ranges.{k}"),
                    format!(
                        "min {} and max {} must be finite with min ≤ max (and > 0 for log)",
                        range.min, range.max
                    ),
                ));
            }
            if spec.grid.contains_key(k) {
                return Err(invalid(
                    o,
                    &format!("random.ranges.{k}"),
                    "also in grid: vary a setting one way",
                ));
            }
        }
    }
    for (k, values) in &spec.grid {
        if values.is_empty() {
            return Err(invalid(o, &format!("grid.{k}"), "no values"));
        }
    }
    check_slurm(o, &spec.slurm)?;
    let grid = grid_points(&spec.grid);
    let random = spec.random.as_ref().map(random_points);
    let mut points = Vec::new();
    for g in &grid {
        match &random {
            None => points.push(g.clone()),
            Some(rs) => points.extend(rs.iter().map(|r| [g.clone(), r.clone()].concat())),
        }
    }
    let mut variants = Vec::new();
    let mut configs = Vec::new();
    for (index, point) in points.into_iter().enumerate() {
        let mut config = base.clone();
        for (key, value) in &point {
            config = set_value(&config, key, value).map_err(|problem| {
                let field = if spec.grid.contains_key(key) {
                    format!("grid.{key}")
                } else {
                    format!("random.ranges.{key}")
                };
                invalid(o, &field, problem)
            })?;
        }
        if let Some(t) = spec.timesteps {
            config.train.total_timesteps = t;
        }
        let values = point
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or(Json::Null)))
            .collect();
        let variant = Variant { index, values };
        config.validate().map_err(|e| SweepError::BadConfig {
            origin: origin.clone(),
            index,
            values: variant.describe(),
            problem: e.to_string(),
        })?;
        variants.push(variant);
        configs.push(config);
    }
    let mut runs = Vec::new();
    for (v, config) in variants.iter().zip(&configs) {
        for (body, body_name) in &bodies {
            for sign in &signs {
                for &seed in &seeds {
                    let index = runs.len();
                    runs.push(Run {
                        index,
                        id: format!("{index:04}-{sign}-{body_name}-c{:02}-s{seed}", v.index),
                        sign: sign.clone(),
                        body: body.clone(),
                        body_name: body_name.clone(),
                        seed,
                        config: v.index,
                        timesteps: config.train.total_timesteps,
                    });
                }
            }
        }
    }
    let signs_dir = std::path::absolute(inputs.signs_dir)
        .map_err(|e| FileError::io(inputs.signs_dir, "resolve", e))?;
    Ok(Planned {
        plan: Plan {
            name,
            signs_dir,
            configs: variants,
            seeds,
            runs,
            slurm: spec.slurm.clone(),
        },
        configs,
    })
}

fn check_slurm(o: &str, s: &SlurmSpec) -> Result<(), SweepError> {
    let time_ok = !s.time.is_empty()
        && s.time
            .chars()
            .all(|c| c.is_ascii_digit() || c == ':' || c == '-')
        && s.time.starts_with(|c: char| c.is_ascii_digit());
    if !time_ok {
        return Err(invalid(
            o,
            "slurm.time",
            format!(
                "`{}`: use minutes, HH:MM:SS or D-HH:MM:SS (Slurm's --time)",
                s.time
            ),
        ));
    }
    let mem_ok = s.mem.starts_with(|c: char| c.is_ascii_digit())
        && s.mem.chars().all(|c| c.is_ascii_alphanumeric());
    if !mem_ok {
        return Err(invalid(
            o,
            "slurm.mem",
            format!("`{}`: e.g. 4G or 4000M (Slurm's --mem)", s.mem),
        ));
    }
    if s.cpus_per_task == Some(0) {
        return Err(invalid(o, "slurm.cpus_per_task", "must be at least 1"));
    }
    if s.max_parallel == Some(0) {
        return Err(invalid(o, "slurm.max_parallel", "must be at least 1"));
    }
    for e in &s.extra {
        if !e.starts_with('-') || e.contains('\n') {
            return Err(invalid(
                o,
                "slurm.extra",
                format!("`{e}`: one sbatch option per item, like --account=lab"),
            ));
        }
    }
    for (field, v) in [
        ("slurm.job_name", &s.job_name),
        ("slurm.partition", &s.partition),
    ] {
        if let Some(v) = v {
            if v.is_empty() || v.chars().any(|c| c.is_whitespace()) {
                return Err(invalid(o, field, format!("`{v}`: no spaces")));
            }
        }
    }
    Ok(())
}

/// Quotes a word for bash.
fn sh(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+%@".contains(c))
    {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// Array task ids as Slurm writes them (`0-3,7,9-10`).
pub fn array_spec(tasks: &[usize]) -> String {
    let mut sorted = tasks.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let mut j = i;
        while j + 1 < sorted.len() && sorted[j + 1] == sorted[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            sorted[i].to_string()
        } else {
            format!("{}-{}", sorted[i], sorted[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

impl Plan {
    /// The batch script for the sweep folder `dir` (absolute), running `signbot` (the
    /// binary's path on the cluster's nodes; `$SIGNBOT` overrides it at run time).
    pub fn script(&self, dir: &Path, signbot: &Path, cpus_per_task: usize) -> String {
        let d = dir.display().to_string();
        let s = &self.slurm;
        let n = self.runs.len();
        let mut out = format!(
            "#!/bin/bash\n\
             # signbot sweep `{name}`: {n} runs of `signbot train` as one Slurm job array.\n\
             # Written by `signbot sweep`; submit it with `signbot sweep submit {dq}` (or sbatch).\n\
             # Task K is run K of plan.json: it trains into runs/<id>/ with configs/cNN.yaml.\n\
             # `bash sweep.sbatch K` runs task K here, without Slurm.\n",
            name = self.name,
            dq = sh(&d),
        );
        let job = s
            .job_name
            .clone()
            .unwrap_or_else(|| format!("signbot-{}", self.name));
        let throttle = s.throttle();
        out.push_str(&format!("#SBATCH --job-name={job}\n"));
        out.push_str(&format!(
            "#SBATCH --array=0-{}{throttle}\n",
            n.saturating_sub(1)
        ));
        out.push_str(&format!("#SBATCH --cpus-per-task={cpus_per_task}\n"));
        out.push_str("#SBATCH --ntasks=1\n");
        out.push_str(&format!("#SBATCH --mem={}\n", s.mem));
        out.push_str(&format!("#SBATCH --time={}\n", s.time));
        out.push_str(&format!("#SBATCH --output={d}/logs/%A_%a.out\n"));
        // A pre-empted task goes back to the queue and trains its run again from the start.
        out.push_str("#SBATCH --requeue\n");
        if let Some(p) = &s.partition {
            out.push_str(&format!("#SBATCH --partition={p}\n"));
        }
        for e in &s.extra {
            out.push_str(&format!("#SBATCH {e}\n"));
        }
        out.push_str(&format!(
            "set -euo pipefail\n\
             signbot=${{SIGNBOT:-{}}}\n\
             sweep={}\n\
             task=${{1:-${{SLURM_ARRAY_TASK_ID:?run with sbatch, or give the task number}}}}\n\
             case \"$task\" in\n",
            sh(&signbot.display().to_string()),
            sh(&d)
        ));
        for r in &self.runs {
            let v = &self.configs[r.config];
            out.push_str(&format!(
                "  {}) run={} args=(--body {} --config \"$sweep/{}\" train --sign {} --seed {} --timesteps {}) ;;\n",
                r.index,
                sh(&r.id),
                sh(&r.body),
                v.file(),
                sh(&r.sign),
                r.seed,
                r.timesteps
            ));
        }
        out.push_str(&format!(
            "  *) echo \"sweep {} has no task $task (0-{})\" >&2; exit 2 ;;\n\
             esac\n\
             echo \"task $task: run $run on $(hostname), job ${{SLURM_JOB_ID:-none}}\" >&2\n\
             exec \"$signbot\" \"${{args[@]}}\" --signs {} --out \"$sweep/runs/$run\" --quiet\n",
            self.name,
            n.saturating_sub(1),
            sh(&self.signs_dir.display().to_string())
        ));
        out
    }

    /// Reads `dir`/plan.json.
    pub fn load(dir: &Path) -> Result<Plan, SweepError> {
        let path = dir.join(PLAN_FILE);
        let text = crate::file::read_text(&path)?;
        Ok(crate::file::parse_json(&text, &path.display().to_string())?)
    }
}

/// Writes a planned sweep into `dir`: the sweep file's text, the plan, the configurations,
/// the script, and the `runs` and `logs` folders. A folder that already holds a plan must
/// hold this one (so a sweep can be re-run to finish what is missing); its results stay.
pub fn write(
    dir: &Path,
    planned: &Planned,
    sweep_text: &str,
    signbot: &Path,
) -> Result<(), SweepError> {
    let plan = &planned.plan;
    if dir.join(PLAN_FILE).exists() {
        let old = Plan::load(dir)?;
        if old != *plan {
            return Err(SweepError::Different {
                dir: dir.to_owned(),
                why: first_difference(&old, plan),
            });
        }
    }
    for sub in ["configs", "runs", "logs"] {
        crate::file::create_dir(&dir.join(sub))?;
    }
    crate::file::write(&dir.join(SWEEP_FILE), sweep_text)?;
    crate::file::write(
        &dir.join(PLAN_FILE),
        serde_json::to_string_pretty(plan).expect("plans serialise") + "\n",
    )?;
    for (v, c) in plan.configs.iter().zip(&planned.configs) {
        let header = format!(
            "# Configuration c{:02} of sweep `{}`: {}\n",
            v.index,
            plan.name,
            v.describe()
        );
        crate::file::write(&dir.join(v.file()), header + &c.to_yaml())?;
    }
    let cpus = plan.slurm.cpus_per_task.unwrap_or_else(|| {
        planned
            .configs
            .iter()
            .map(|c| c.train.n_envs)
            .max()
            .unwrap_or(1)
    });
    let abs = std::path::absolute(dir).map_err(|e| FileError::io(dir, "resolve", e))?;
    let script = dir.join(SCRIPT_FILE);
    crate::file::write(&script, plan.script(&abs, signbot, cpus))?;
    Ok(())
}

fn first_difference(old: &Plan, new: &Plan) -> String {
    if old.name != new.name {
        return format!("name `{}`, not `{}`", old.name, new.name);
    }
    if old.runs.len() != new.runs.len() {
        return format!("{} runs, not {}", old.runs.len(), new.runs.len());
    }
    if old.configs != new.configs {
        return "other configurations".into();
    }
    if let Some((a, _)) = old.runs.iter().zip(&new.runs).find(|(a, b)| a != b) {
        return format!("run {} is `{}`", a.index, a.id);
    }
    "other settings".into()
}

/// What a run's folder holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Finished: the results in its policy.yaml.
    Done(Results),
    /// Nothing finished yet.
    Missing,
    /// A policy.yaml that cannot be read, or that is not this run's.
    Unreadable(String),
}

/// Reads run `run`'s folder in the sweep folder `dir`.
pub fn outcome(dir: &Path, run: &Run) -> Outcome {
    let path = dir.join("runs").join(&run.id).join(CONTRACT_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Outcome::Missing,
        Err(e) => return Outcome::Unreadable(format!("{}: {e}", path.display())),
    };
    let c = match Contract::from_yaml(&text) {
        Ok(c) => c,
        Err(e) => return Outcome::Unreadable(format!("{}: {e}", path.display())),
    };
    let mine = c.sign == run.sign && c.body.name == run.body_name && c.results.seed == run.seed;
    if !mine {
        return Outcome::Unreadable(format!(
            "{}: holds sign `{}`, body `{}`, seed {}, not this run's",
            path.display(),
            c.sign,
            c.body.name,
            c.results.seed
        ));
    }
    Outcome::Done(c.results)
}

/// One configuration's seeds table on one body.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConfigTable {
    /// The configuration.
    pub config: usize,
    /// Its varied values.
    pub values: BTreeMap<String, Json>,
    /// The body.
    pub body: String,
    /// Finished runs, one row per sign with any.
    pub table: SeedTable,
}

/// The best configuration of one sign on one body: highest mean score.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Best {
    /// The sign.
    pub sign: String,
    /// The body.
    pub body: String,
    /// The configuration.
    pub config: usize,
    /// Its varied values.
    pub values: BTreeMap<String, Json>,
    /// Mean policy score over its finished seeds.
    pub mean: f64,
    /// Their sample standard deviation.
    pub std: f64,
    /// Finished seeds.
    pub runs: usize,
    /// Ideal retargeting's score.
    pub retarget: f64,
}

/// A run without results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unfinished {
    /// The run (array task).
    pub index: usize,
    /// Its folder under `runs/`.
    pub id: String,
    /// Why: `not finished`, or what is wrong with its folder.
    pub why: String,
}

/// Everything a sweep produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Collected {
    /// The sweep's name.
    pub name: String,
    /// Runs planned.
    pub planned: usize,
    /// Runs finished (each counted once).
    pub finished: usize,
    /// Physics steps each score is over.
    pub steps: usize,
    /// One table per configuration and body.
    pub tables: Vec<ConfigTable>,
    /// The best configuration per sign and body.
    pub best: Vec<Best>,
    /// Runs without results.
    pub unfinished: Vec<Unfinished>,
}

/// Gathers every finished run of the sweep in `dir`.
pub fn collect(dir: &Path, plan: &Plan) -> Collected {
    let outcomes: Vec<Outcome> = plan.runs.iter().map(|r| outcome(dir, r)).collect();
    let mut unfinished = Vec::new();
    for (r, o) in plan.runs.iter().zip(&outcomes) {
        let why = match o {
            Outcome::Done(_) => continue,
            Outcome::Missing => "not finished".to_string(),
            Outcome::Unreadable(e) => e.clone(),
        };
        unfinished.push(Unfinished {
            index: r.index,
            id: r.id.clone(),
            why,
        });
    }
    let mut bodies: Vec<&str> = Vec::new();
    let mut signs: Vec<&str> = Vec::new();
    for r in &plan.runs {
        if !bodies.contains(&r.body_name.as_str()) {
            bodies.push(&r.body_name);
        }
        if !signs.contains(&r.sign.as_str()) {
            signs.push(&r.sign);
        }
    }
    let mut tables = Vec::new();
    for v in &plan.configs {
        for body in &bodies {
            let mut rows = Vec::new();
            for sign in &signs {
                let results: Vec<Results> = plan
                    .runs
                    .iter()
                    .zip(&outcomes)
                    .filter(|(r, _)| r.config == v.index && r.body_name == *body && r.sign == *sign)
                    .filter_map(|(_, o)| match o {
                        Outcome::Done(res) => Some(res.clone()),
                        _ => None,
                    })
                    .collect();
                if !results.is_empty() {
                    rows.push(SeedRow::from_results(sign, &results));
                }
            }
            tables.push(ConfigTable {
                config: v.index,
                values: v.values.clone(),
                body: body.to_string(),
                table: SeedTable {
                    steps: EVAL_STEPS,
                    seeds: plan.seeds.len() as u64,
                    rows,
                },
            });
        }
    }
    let mut best: Vec<Best> = Vec::new();
    for body in &bodies {
        for sign in &signs {
            let candidates = tables.iter().filter(|t| t.body == *body).filter_map(|t| {
                t.table
                    .rows
                    .iter()
                    .find(|r| r.sign == *sign)
                    .map(|r| (t, r))
            });
            let mut top: Option<(&ConfigTable, &SeedRow)> = None;
            for (t, r) in candidates {
                // Ties keep the lower configuration number.
                if top.is_none_or(|(_, b)| r.mean > b.mean) {
                    top = Some((t, r));
                }
            }
            if let Some((t, r)) = top {
                best.push(Best {
                    sign: sign.to_string(),
                    body: body.to_string(),
                    config: t.config,
                    values: t.values.clone(),
                    mean: r.mean,
                    std: r.std,
                    runs: r.scores.len(),
                    retarget: r.retarget,
                });
            }
        }
    }
    Collected {
        name: plan.name.clone(),
        planned: plan.runs.len(),
        finished: outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Done(_)))
            .count(),
        steps: EVAL_STEPS,
        tables,
        best,
        unfinished,
    }
}

impl Collected {
    /// The tables in Markdown: one seeds table per configuration and body, then the best
    /// configuration per sign, then the runs without results.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "# Sweep `{}`: {} of {} runs finished\n\nScores out of {} (physics steps at the \
             best possible reward 1 each).\n",
            self.name, self.finished, self.planned, self.steps
        );
        for t in &self.tables {
            s.push_str(&format!(
                "\n## c{:02} on {}: {}\n\n",
                t.config,
                t.body,
                describe_values(&t.values)
            ));
            if t.table.rows.is_empty() {
                s.push_str("No finished runs.\n");
            } else {
                s.push_str(&t.table.markdown());
            }
        }
        s.push_str(
            "\n## Best configuration per sign\n\n| sign | body | configuration | policy (mean ± std) | seeds | retargeting | policy / retargeting |\n|---|---|---|---:|---:|---:|---:|\n",
        );
        for b in &self.best {
            s.push_str(&format!(
                "| {} | {} | c{:02}: {} | {:.1} ± {:.1} | {} | {:.1} | {:.4} |\n",
                b.sign,
                b.body,
                b.config,
                describe_values(&b.values),
                b.mean,
                b.std,
                b.runs,
                b.retarget,
                b.mean / b.retarget
            ));
        }
        if !self.unfinished.is_empty() {
            s.push_str("\n## Runs without results\n\n");
            for u in &self.unfinished {
                s.push_str(&format!("- run {} (`{}`): {}\n", u.index, u.id, u.why));
            }
        }
        s
    }
}

/// A Slurm array task's state, as `squeue` or `sacct` report it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskState {
    /// The array's job id.
    pub job: u64,
    /// The array task (the run's number).
    pub task: usize,
    /// Slurm's state word: PENDING, RUNNING, COMPLETED, FAILED, TIMEOUT, PREEMPTED, …
    pub state: String,
}

impl TaskState {
    /// Queued or running: neither finished nor failed yet.
    pub fn active(&self) -> bool {
        matches!(
            self.state.as_str(),
            "PENDING"
                | "RUNNING"
                | "CONFIGURING"
                | "COMPLETING"
                | "REQUEUED"
                | "RESIZING"
                | "SUSPENDED"
                | "REQUEUE_HOLD"
                | "REQUEUE_FED"
                | "SIGNALING"
                | "STAGE_OUT"
        )
    }
}

/// Parses `squeue -h -r -t all -o '%i|%T'` or `sacct -n -P -X -o JobID,State` lines: array
/// tasks are `JOB_TASK`; other lines (a pending range `JOB_[4-7]`, plain jobs) are skipped.
/// sacct's `CANCELLED by 0` keeps its first word.
pub fn parse_task_states(text: &str) -> Vec<TaskState> {
    text.lines()
        .filter_map(|line| {
            let mut fields = line.trim().split('|');
            let id = fields.next()?;
            let state = fields
                .next()?
                .split_whitespace()
                .next()?
                .trim_end_matches('+');
            let (job, task) = id.split_once('_')?;
            Some(TaskState {
                job: job.parse().ok()?,
                task: task.parse().ok()?,
                state: state.to_owned(),
            })
        })
        .collect()
}

/// One submission in jobs.tsv.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submission {
    /// The array's job id.
    pub job: u64,
    /// The tasks it asked for.
    pub tasks: Vec<usize>,
}

/// Parses `0-3,7,9-10` (and a `%N` throttle, ignored).
pub fn parse_array_spec(spec: &str) -> Option<Vec<usize>> {
    let spec = spec.split('%').next()?;
    let mut out = Vec::new();
    for part in spec.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (a.parse().ok()?, b.parse().ok()?);
                if a > b {
                    return None;
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().ok()?),
        }
    }
    Some(out)
}

/// Reads jobs.tsv (missing: nothing submitted yet); the error names the line.
pub fn submissions(dir: &Path) -> Result<Vec<Submission>, SweepError> {
    let path = dir.join(JOBS_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(FileError::io(&path, "read", e).into()),
    };
    let origin = path.display().to_string();
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|(i, l)| {
            let mut f = l.split('\t');
            let job = f.next().and_then(|j| j.trim().parse().ok());
            let tasks = f.next().and_then(|t| parse_array_spec(t.trim()));
            match (job, tasks) {
                (Some(job), Some(tasks)) => Ok(Submission { job, tasks }),
                _ => Err(invalid(
                    &origin,
                    &format!("line {}", i + 1),
                    format!("`{l}`: expected JOB_ID<TAB>TASKS"),
                )),
            }
        })
        .collect()
}

/// The line jobs.tsv gets for a submission.
pub fn submission_line(job: u64, tasks: &[usize]) -> String {
    format!("{job}\t{}\n", array_spec(tasks))
}

/// Where a run stands.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunStatus {
    /// The run (array task).
    pub index: usize,
    /// Its folder under `runs/`.
    pub id: String,
    /// `done`, `pending`, `running` (Slurm's active states, lower case), `failed`, or
    /// `not submitted`.
    pub state: String,
    /// The newest job that asked for it.
    pub job: Option<u64>,
    /// Slurm's own word for it when known (FAILED, TIMEOUT, PREEMPTED, …), or the reason it
    /// counts as failed.
    pub detail: Option<String>,
    /// Its policy score, when done.
    pub score: Option<f64>,
}

/// Each run's status from its folder, the submissions and Slurm's task states (newest
/// submission first; squeue's states before sacct's).
pub fn status(
    dir: &Path,
    plan: &Plan,
    submitted: &[Submission],
    states: &[TaskState],
) -> Vec<RunStatus> {
    plan.runs
        .iter()
        .map(|r| {
            let job = submitted
                .iter()
                .rev()
                .find(|s| s.tasks.contains(&r.index))
                .map(|s| s.job);
            let slurm = job.and_then(|j| states.iter().find(|t| t.job == j && t.task == r.index));
            // A queued or running task may be about to write its results: it is not failed.
            let (state, detail, score) = match (outcome(dir, r), job, slurm) {
                (Outcome::Done(res), ..) => ("done".to_string(), None, Some(res.score)),
                (_, _, Some(t)) if t.active() => (t.state.to_lowercase(), None, None),
                (Outcome::Unreadable(e), ..) => ("failed".to_string(), Some(e), None),
                (Outcome::Missing, None, _) => ("not submitted".to_string(), None, None),
                (Outcome::Missing, Some(_), Some(t)) => {
                    ("failed".to_string(), Some(t.state.clone()), None)
                }
                (Outcome::Missing, Some(_), None) => (
                    "failed".to_string(),
                    Some("not in the queue and no results".into()),
                    None,
                ),
            };
            RunStatus {
                index: r.index,
                id: r.id.clone(),
                state,
                job,
                detail,
                score,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs<'a>(
        origin: &'a Path,
        base: &'a Config,
        available: &'a [String],
        body: &'a dyn Fn(&str) -> Result<String, String>,
    ) -> PlanInputs<'a> {
        PlanInputs {
            origin,
            base,
            signs_dir: Path::new("policies"),
            available,
            body_name: body,
        }
    }

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    fn plan_text(text: &str) -> Result<Planned, SweepError> {
        let base = Config::default();
        let available = names(&["above", "fs-a", "yes"]);
        let body = |b: &str| match b {
            "signbot" | "gr1t2" => Ok(b.to_string()),
            _ => Err("unknown body".to_string()),
        };
        let spec = SweepSpec::from_yaml(text, "s.yaml")?;
        plan(
            &spec,
            &inputs(Path::new("s.yaml"), &base, &available, &body),
        )
    }

    #[test]
    fn a_grid_makes_every_combination_of_every_run() {
        let p = plan_text(
            "signs: [yes, fs-a]\nbodies: [signbot, gr1t2]\nseeds: 2\ntimesteps: 8192\n\
             grid:\n  train.ppo.learning_rate: [1.0e-4, 3.0e-4]\n  reward.k_ee: [20, 40, 80]\n",
        )
        .unwrap();
        assert_eq!(p.plan.name, "s");
        assert_eq!(p.plan.configs.len(), 6);
        assert_eq!(p.plan.runs.len(), 6 * 2 * 2 * 2);
        // The first setting (sorted) varies slowest: reward.k_ee, then the learning rate.
        assert_eq!(p.configs[0].reward.k_ee, 20.0);
        assert_eq!(p.configs[0].train.ppo.learning_rate, 1.0e-4);
        assert_eq!(p.configs[1].train.ppo.learning_rate, 3.0e-4);
        assert_eq!(p.configs[5].reward.k_ee, 80.0);
        assert!(p.configs.iter().all(|c| c.train.total_timesteps == 8192));
        assert_eq!(
            p.plan.configs[1].describe(),
            "reward.k_ee = 20, train.ppo.learning_rate = 0.0003"
        );
        let r = &p.plan.runs[5];
        assert_eq!((r.index, r.config, r.body.as_str()), (5, 0, "gr1t2"));
        assert_eq!((r.sign.as_str(), r.seed), ("yes", 1));
        assert_eq!(r.id, "0005-yes-gr1t2-c00-s1");
        let ids: std::collections::BTreeSet<_> = p.plan.runs.iter().map(|r| &r.id).collect();
        assert_eq!(ids.len(), p.plan.runs.len());
    }

    #[test]
    fn random_configurations_are_seeded_and_in_range() {
        let text = "signs: all\nseeds: [3, 5]\nrandom:\n  samples: 4\n  seed: 7\n  ranges:\n    \
                    train.ppo.learning_rate: {min: 1.0e-5, max: 1.0e-3, log: true}\n    \
                    train.env.action_scale: {min: 0.02, max: 0.1}\n";
        let a = plan_text(text).unwrap();
        let b = plan_text(text).unwrap();
        assert_eq!(a.plan, b.plan);
        assert_eq!(a.plan.configs.len(), 4);
        assert_eq!(a.plan.runs.len(), 4 * 3 * 2);
        assert_eq!(a.plan.seeds, [3, 5]);
        let lrs: Vec<f64> = a
            .configs
            .iter()
            .map(|c| c.train.ppo.learning_rate)
            .collect();
        assert!(
            lrs.iter().all(|&l| (1.0e-5..=1.0e-3).contains(&l)),
            "{lrs:?}"
        );
        assert!(lrs.windows(2).any(|w| w[0] != w[1]));
        for c in &a.configs {
            assert!((0.02..=0.1).contains(&c.train.env.action_scale));
        }
        let other = plan_text(&text.replace("seed: 7", "seed: 8")).unwrap();
        assert_ne!(other.configs[0].train.ppo.learning_rate, lrs[0]);
    }

    #[test]
    fn errors_name_the_field() {
        let err = |t: &str| plan_text(t).err().expect("an error").to_string();
        let e = err("signs: [yes]\ngrid:\n  train.ppo.lr: [1]\n");
        assert!(
            e.contains("grid.train.ppo.lr") && e.contains("no setting `lr`"),
            "{e}"
        );
        assert!(e.contains("learning_rate"), "{e}");
        let e = err("signs: [nope]\n");
        assert!(e.starts_with("s.yaml: signs: no sign `nope`"), "{e}");
        let e = err("signs: [yes]\nbodies: [robot9]\n");
        assert!(e.contains("bodies: `robot9`: unknown body"), "{e}");
        let e = err("signs: [yes]\ngrid:\n  train.ppo.learning_rate: [fast]\n");
        assert!(
            e.contains("grid.train.ppo.learning_rate: value fast"),
            "{e}"
        );
        let e = err("signs: [yes]\ngrid:\n  reward.k_ee: [-1]\n");
        assert!(
            e.contains("configuration c00 (reward.k_ee = -1): reward.k_ee"),
            "{e}"
        );
        let e = err("signs: [yes]\ntimesteps: 10\n");
        assert!(e.contains("train.total_timesteps"), "{e}");
        let e = err("signs: [yes]\nseedz: 3\n");
        assert!(e.contains("seedz") && e.contains("line 2"), "{e}");
        let e = err("signs: [yes]\nslurm: {time: soon}\n");
        assert!(e.contains("slurm.time: `soon`"), "{e}");
        let e = err("signs: [yes]\ngrid:\n  train.ppo: [1]\n");
        assert!(e.contains("is a section"), "{e}");
        let e = err("signs: [yes]\nseeds: [1, 1]\n");
        assert!(e.contains("seeds: a seed is listed twice"), "{e}");
    }

    #[test]
    fn the_script_runs_each_task_as_one_train() {
        let p = plan_text(
            "name: demo\nsigns: [yes, above]\nseeds: 2\ntimesteps: 8192\n\
             slurm: {time: '00:10:00', max_parallel: 2, partition: gpu, extra: [--account=lab]}\n",
        )
        .unwrap();
        let s = p
            .plan
            .script(Path::new("/data/my sweep"), Path::new("/opt/signbot"), 2);
        assert!(s.starts_with("#!/bin/bash\n"));
        for line in [
            "#SBATCH --job-name=signbot-demo",
            "#SBATCH --array=0-3%2",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --time=00:10:00",
            "#SBATCH --output=/data/my sweep/logs/%A_%a.out",
            "#SBATCH --partition=gpu",
            "#SBATCH --account=lab",
            "signbot=${SIGNBOT:-/opt/signbot}",
            "sweep='/data/my sweep'",
            "  1) run=0001-yes-signbot-c00-s1 args=(--body signbot --config \"$sweep/configs/c00.yaml\" train --sign yes --seed 1 --timesteps 8192) ;;",
            "  3) run=0003-above-signbot-c00-s1 args=(--body signbot --config \"$sweep/configs/c00.yaml\" train --sign above --seed 1 --timesteps 8192) ;;",
        ] {
            assert!(s.lines().any(|l| l == line), "missing {line:?} in\n{s}");
        }
        assert!(!s.contains("  4) "));
    }

    #[test]
    fn array_specs_round_trip() {
        assert_eq!(array_spec(&[0, 1, 2, 3, 7, 9, 10]), "0-3,7,9-10");
        assert_eq!(array_spec(&[5]), "5");
        assert_eq!(
            parse_array_spec("0-3,7,9-10%2").unwrap(),
            [0, 1, 2, 3, 7, 9, 10]
        );
        assert_eq!(parse_array_spec("3-1"), None);
        assert_eq!(parse_array_spec("x"), None);
    }

    #[test]
    fn slurm_states_parse_from_squeue_and_sacct() {
        // As Slurm 22.05 printed them here.
        let squeue = "12_0|COMPLETED\n12_1|RUNNING\n12_[2-3%1]|PENDING\n12_4|FAILED\n";
        let sacct = "12_5|CANCELLED by 0|0:15\n12_6|TIMEOUT|0:0\n13|COMPLETED|0:0\n";
        let mut s = parse_task_states(squeue);
        s.extend(parse_task_states(sacct));
        let got: Vec<(u64, usize, &str, bool)> = s
            .iter()
            .map(|t| (t.job, t.task, t.state.as_str(), t.active()))
            .collect();
        assert_eq!(
            got,
            [
                (12, 0, "COMPLETED", false),
                (12, 1, "RUNNING", true),
                (12, 4, "FAILED", false),
                (12, 5, "CANCELLED", false),
                (12, 6, "TIMEOUT", false),
            ]
        );
    }

    #[test]
    fn jobs_file_errors_name_the_line() {
        let dir = std::env::temp_dir().join(format!("signbot-sweep-jobs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(JOBS_FILE), "7\t0-3\n9\t2\nbad line\n").unwrap();
        let e = submissions(&dir).unwrap_err().to_string();
        assert!(e.contains("jobs.tsv: line 3: `bad line`"), "{e}");
        std::fs::write(
            dir.join(JOBS_FILE),
            submission_line(7, &[0, 1, 2, 3]) + "9\t2\n",
        )
        .unwrap();
        let s = submissions(&dir).unwrap();
        assert_eq!(
            s[0],
            Submission {
                job: 7,
                tasks: vec![0, 1, 2, 3]
            }
        );
        assert_eq!(
            s[1],
            Submission {
                job: 9,
                tasks: vec![2]
            }
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
