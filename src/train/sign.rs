//! Learning one sign end to end: train, export, verify the export in tract, score it the
//! way the node will run it, and save the sign's policy folder.

use super::export::{export, RunFacts};
use super::plot;
use super::{train, CurvePoint, TrainError, Trained, EVAL_STEPS};
use crate::config::TrainConfig;
use crate::imitation::{Reward, RewardConfig};
use crate::model::Model;
use crate::motion::library::{SignKind, SignSource};
use crate::motion::Clip;
use crate::policy::contract::{Results, RobotScore, CONTRACT_FILE, ONNX_FILE};
use crate::policy::{Contract, Policy};
use crate::sim::{Sim, SimConfig};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A learned sign.
pub struct SignPolicy {
    /// The ONNX file's bytes.
    pub onnx: Vec<u8>,
    /// Its contract (scores from the tract run of the exported file).
    pub contract: Contract,
    /// The training run.
    pub trained: Trained,
    /// The exported policy, loaded back and verified.
    pub policy: Arc<Policy>,
}

/// Scores `controller`'s kind on `clip` the paper's way, on each robot of
/// [`super::eval_robots`] (the body as described first).
fn score(
    model: &Arc<Model>,
    sim: &SimConfig,
    reward: &RewardConfig,
    clip: &Clip,
    controller: &mut dyn crate::imitation::Controller,
) -> Result<Vec<f64>, TrainError> {
    let mut s = Sim::new(model, sim)?;
    let r = Reward::new(model, reward)?;
    super::scores_on(&mut s, &super::eval_robots(model), clip, controller, &r)
}

/// The scores on each robot, for the contract (none for signbot's body).
fn robot_scores(model: &Model, policy: &[f64], retarget: &[f64]) -> Vec<RobotScore> {
    if model.servo().is_none() {
        return Vec::new();
    }
    super::eval_robots(model)
        .iter()
        .zip(policy.iter().zip(retarget))
        .map(|((name, _), (p, r))| RobotScore {
            robot: (*name).to_owned(),
            score: *p,
            retarget_score: *r,
        })
        .collect()
}

/// Trains a policy for the sign `sign` (its file, and `clip`, the reference it gives),
/// exports it and checks the export.
pub fn learn_sign(
    model: &Arc<Model>,
    sim: &SimConfig,
    reward: &RewardConfig,
    cfg: &TrainConfig,
    sign: &SignSource,
    clip: &Clip,
    progress: impl FnMut(&CurvePoint),
) -> Result<SignPolicy, TrainError> {
    let cfg = &super::for_body(cfg, model);
    let trained = train(model, sim, reward, clip, cfg, progress)?;
    // Retargeting was scored on the same robots by training, which held the policy to it.
    let retarget_scores = trained.retarget_scores.clone();
    let retarget_score = retarget_scores[0];
    let facts = RunFacts {
        sign: &sign.name,
        sign_text: &sign.text,
        // A lexicon sign's file is the binary's (its hash pins the text); others sit beside
        // the contract.
        sign_file: if sign.in_lexicon() {
            &sign.origin
        } else {
            sign.kind.file_name()
        },
        clip,
        env: &cfg.env,
        physics_hz: sim.physics_hz,
        training: serde_yaml::to_value(cfg).expect("training configs serialise"),
        results: Results {
            score: trained.best_score,
            retarget_score,
            robots: Vec::new(),
            initial_score: trained.initial_score,
            final_score: trained.final_score,
            steps: EVAL_STEPS,
            samples: trained.timesteps,
            wall_s: trained.seconds,
            best_update: trained.best_update,
            seed: cfg.seed,
        },
    };
    let (onnx, mut contract) = export(&trained.agent, model, facts);
    let policy = Policy::from_parts(
        contract.clone(),
        &onnx,
        model,
        sim.physics_hz,
        &sign.text,
        Path::new(CONTRACT_FILE),
    )?;
    let policy = Arc::new(policy);
    let mut controller = policy.controller(model, sim.physics_hz, 0.0)?;
    // The contract states what the file scores when the node runs it, not the trainer's copy.
    let scores = score(model, sim, reward, clip, &mut controller)?;
    contract.results.score = scores[0];
    contract.results.robots = robot_scores(model, &scores, &retarget_scores);
    Ok(SignPolicy {
        onnx,
        contract,
        trained,
        policy,
    })
}

impl SignPolicy {
    /// Writes `policy.onnx`, `policy.yaml`, `training.csv` and `training.png` into `dir`
    /// (created if needed), and the sign's file (`sign.toml` or `clip.json`) if neither the
    /// folder nor its parent has one and the sign is not the built-in lexicon's.
    pub fn save(&self, dir: &Path, sign: &SignSource) -> Result<Vec<PathBuf>, TrainError> {
        crate::file::create_dir(dir)?;
        let mut written = Vec::new();
        let mut put = |name: &str, bytes: &[u8]| -> Result<(), TrainError> {
            let p = dir.join(name);
            crate::file::write(&p, bytes)?;
            written.push(p);
            Ok(())
        };
        put(ONNX_FILE, &self.onnx)?;
        let header = format!(
            "# The contract of policy.onnx, the learned policy for the sign `{}`.\n\
             # Written by `signbot train`; the node checks every field when it loads the policy.\n",
            self.contract.sign
        );
        put(
            CONTRACT_FILE,
            format!("{header}{}", self.contract.to_yaml()).as_bytes(),
        )?;
        put("training.csv", plot::csv(&self.trained.curve).as_bytes())?;
        put(
            "training.png",
            &plot::png(
                &self.trained.curve,
                &plot::Reference::of(&self.contract.results),
            ),
        )?;
        // A body's policy folder inside the sign's folder (`father/gr1t2/`) uses the sign's file.
        let holds_sign = |d: &Path| {
            [SignKind::Toml, SignKind::Clip]
                .iter()
                .any(|k| d.join(k.file_name()).exists())
        };
        let has_one = holds_sign(dir) || dir.parent().is_some_and(holds_sign);
        if !has_one && !sign.in_lexicon() {
            put(sign.kind.file_name(), sign.text.as_bytes())?;
        }
        Ok(written)
    }
}
