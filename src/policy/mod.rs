//! Learned policies: the sign contract that travels with each ONNX file, and inference with
//! tract.
//!
//! A policy lives in `policies/<sign>/` as `policy.onnx` (the deterministic network with the
//! observation normalisation baked in) and `policy.yaml` (its [`Contract`]). Loading checks
//! the contract against the body, the physics rate, the sign file and the ONNX file itself,
//! and refuses any mismatch with an error naming the file and field.

pub mod contract;

pub use contract::{Contract, CONTRACT_FILE, ONNX_FILE};

use crate::config::{EnvConfig, Invalid};
use crate::imitation::env::{obs_size, Actor, PolicyController};
use crate::imitation::ControlError;
use crate::model::Model;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tract_onnx::prelude::*;

/// An ONNX policy file compiled by tract for a fixed input of `batch` × `inputs` values.
pub fn tract_plan(onnx: &[u8], batch: usize, inputs: usize) -> TractResult<Arc<TypedSimplePlan>> {
    tract_onnx::onnx()
        .model_for_read(&mut std::io::Cursor::new(onnx))?
        .with_input_fact(0, f32::fact([batch, inputs]).into())?
        .into_optimized()?
        .into_runnable()
}

/// Errors loading or running a policy.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// A file could not be read.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// The contract does not parse.
    #[error("{path}: {message}")]
    Contract {
        /// The contract file.
        path: PathBuf,
        /// What is wrong (names the field).
        message: String,
    },
    /// The contract and what it describes disagree.
    #[error("{path}: `{field}` is {found} but {expected}; retrain or re-export the policy")]
    Mismatch {
        /// The contract file.
        path: PathBuf,
        /// The contract field.
        field: String,
        /// What the node needs.
        expected: String,
        /// What the contract or file says.
        found: String,
    },
    /// tract could not load the network.
    #[error("{path}: not a usable ONNX policy: {message}")]
    Onnx {
        /// The ONNX file.
        path: PathBuf,
        /// tract's message.
        message: String,
    },
}

/// A loaded, verified policy.
pub struct Policy {
    contract: Contract,
    plan: Arc<TypedSimplePlan>,
    origin: PathBuf,
}

impl std::fmt::Debug for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Policy")
            .field("sign", &self.contract.sign)
            .field("origin", &self.origin)
            .finish()
    }
}

/// Where the policy of a sign for `model`'s body lives: the sign's folder itself for
/// signbot's own body, a sub-folder named after any other body (`father/gr1t2/`). A policy
/// drives only the body it was trained on.
pub fn folder(sign_folder: &Path, model: &Model) -> PathBuf {
    if model.name == "signbot" {
        sign_folder.to_path_buf()
    } else {
        sign_folder.join(&model.name)
    }
}

/// True if `dir` holds a policy (its contract file exists).
pub fn exists(dir: &Path) -> bool {
    dir.join(CONTRACT_FILE).is_file()
}

impl Policy {
    /// Loads `dir/policy.yaml` and the ONNX file it names and checks both against the body
    /// `model`, the physics rate and the text of the sign file the policy imitates.
    pub fn load(
        dir: &Path,
        model: &Model,
        physics_hz: f64,
        sign_text: &str,
    ) -> Result<Self, PolicyError> {
        let path = dir.join(CONTRACT_FILE);
        let text = crate::file::read_text(&path)?;
        let contract = Contract::from_yaml(&text).map_err(|message| PolicyError::Contract {
            path: path.clone(),
            message,
        })?;
        let onnx_path = dir.join(&contract.onnx.file);
        let bytes = crate::file::read_bytes(&onnx_path)?;
        Self::from_parts(contract, &bytes, model, physics_hz, sign_text, &path)
    }

    /// A policy from its contract and ONNX bytes; `origin` names the contract in errors.
    pub fn from_parts(
        contract: Contract,
        onnx: &[u8],
        model: &Model,
        physics_hz: f64,
        sign_text: &str,
        origin: &Path,
    ) -> Result<Self, PolicyError> {
        let mismatch = |field: &str, expected: String, found: String| PolicyError::Mismatch {
            path: origin.to_path_buf(),
            field: field.into(),
            expected,
            found,
        };
        let digest = contract::sha256_hex(onnx);
        if digest != contract.onnx.sha256 {
            return Err(mismatch(
                "onnx.sha256",
                format!("the file {} hashes to {digest}", contract.onnx.file),
                contract.onnx.sha256.clone(),
            ));
        }
        if contract.body.sha256 != model.digest() {
            return Err(mismatch(
                "body",
                format!(
                    "the body is `{}` (URDF and description hash to {})",
                    model.name,
                    model.digest()
                ),
                format!(
                    "a policy trained on `{}` ({})",
                    contract.body.name, contract.body.sha256
                ),
            ));
        }
        let names: Vec<&str> = model.dofs().iter().map(|d| d.name.as_str()).collect();
        if contract.action.joints.len() != names.len() {
            return Err(mismatch(
                "action.joints",
                format!("the body has {} joints", names.len()),
                format!("a list of {}", contract.action.joints.len()),
            ));
        }
        if let Some(i) = (0..names.len()).find(|&i| contract.action.joints[i] != names[i]) {
            return Err(mismatch(
                &format!("action.joints[{i}]"),
                format!("the body's joint {i} is `{}`", names[i]),
                format!("`{}`", contract.action.joints[i]),
            ));
        }
        let history = contract.observation.history_steps;
        let n_obs = obs_size(names.len(), history);
        if contract.observation.size != n_obs {
            return Err(mismatch(
                "observation.size",
                format!("this body's observation has {n_obs} values"),
                contract.observation.size.to_string(),
            ));
        }
        let layout = contract::Block::layout(names.len(), history);
        if contract.observation.layout != layout {
            return Err(mismatch(
                "observation.layout",
                format!("this build observes {}", contract::Block::describe(&layout)),
                contract::Block::describe(&contract.observation.layout),
            ));
        }
        if (contract.rates.physics_hz - physics_hz).abs() > 1e-9 {
            return Err(mismatch(
                "rates.physics_hz",
                format!("the simulator runs at {physics_hz} Hz"),
                contract.rates.physics_hz.to_string(),
            ));
        }
        let env = contract.env_config();
        env.repeat(physics_hz).map_err(|e| {
            mismatch(
                "rates.policy_hz",
                e.to_string(),
                contract.rates.policy_hz.to_string(),
            )
        })?;
        env.validate()
            .map_err(|e| mismatch("action", e.to_string(), format!("{:?}", contract.action)))?;
        let sign_digest = contract::sha256_hex(sign_text.as_bytes());
        if sign_digest != contract.reference.sign_sha256 {
            return Err(mismatch(
                "reference.sign_sha256",
                format!("the sign file now hashes to {sign_digest} (it changed since training)"),
                contract.reference.sign_sha256.clone(),
            ));
        }
        let onnx_error = |e: TractError| PolicyError::Onnx {
            path: origin.with_file_name(&contract.onnx.file),
            message: format!("{e:#}"),
        };
        let plan = tract_plan(onnx, 1, n_obs).map_err(onnx_error)?;
        let policy = Policy {
            contract,
            plan,
            origin: origin.to_path_buf(),
        };
        // The declared shapes are not enough: run it once and look at what comes out.
        let out = policy
            .run_once(&vec![0.0; n_obs])
            .map_err(|message| PolicyError::Onnx {
                path: origin.with_file_name(&policy.contract.onnx.file),
                message,
            })?;
        if out.len() != names.len() {
            return Err(mismatch(
                "onnx output",
                format!("{} actions", names.len()),
                format!("{} values", out.len()),
            ));
        }
        Ok(policy)
    }

    /// The contract.
    pub fn contract(&self) -> &Contract {
        &self.contract
    }

    /// Where the contract was read from.
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// The environment settings the policy was trained with (what the controller needs).
    pub fn env_config(&self) -> EnvConfig {
        self.contract.env_config()
    }

    fn run_once(&self, obs: &[f32]) -> Result<Vec<f32>, String> {
        let input = Tensor::from_shape(&[1, obs.len()], obs).map_err(|e| format!("{e:#}"))?;
        let out = self
            .plan
            .run(tvec!(input.into()))
            .map_err(|e| format!("{e:#}"))?;
        let view = out[0]
            .to_plain_array_view::<f32>()
            .map_err(|e| format!("{e:#}"))?;
        Ok(view.iter().copied().collect())
    }

    /// The action for one raw observation (batch 1).
    pub fn run(&self, obs: &[f32], action: &mut [f32]) -> Result<(), ControlError> {
        if obs.len() != self.contract.observation.size {
            return Err(ControlError::Inference(format!(
                "observation has {} values, the policy takes {}",
                obs.len(),
                self.contract.observation.size
            )));
        }
        let out = self.run_once(obs).map_err(ControlError::Inference)?;
        if out.len() != action.len() {
            return Err(ControlError::Inference(format!(
                "policy gave {} actions, expected {}",
                out.len(),
                action.len()
            )));
        }
        action.copy_from_slice(&out);
        Ok(())
    }

    /// A closed-loop controller running this policy along a reference whose clip time zero
    /// is at `start`.
    pub fn controller(
        self: &Arc<Self>,
        model: &Arc<Model>,
        physics_hz: f64,
        start: f64,
    ) -> Result<PolicyController<Arc<Policy>>, Invalid> {
        PolicyController::new(
            Arc::clone(self),
            &self.env_config(),
            model,
            physics_hz,
            self.contract.reference.duration_s,
            start,
        )
    }
}

impl Actor for Arc<Policy> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), ControlError> {
        self.run(obs, action)
    }
}
