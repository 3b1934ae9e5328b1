//! Export of a trained agent: the deterministic policy as ONNX (built from `tract_onnx::pb`,
//! the ONNX protobuf types) and its [`Contract`].
//!
//! The graph takes raw observations and gives clipped actions:
//! `Sub(mean) → Mul(1/σ) → Clip(±10) → [Gemm → Tanh]… → Gemm → Clip(±1)`, opset 17, IR 8,
//! with a symbolic batch dimension.

use super::ppo::Agent;
use crate::config::EnvConfig;
use crate::model::Model;
use crate::motion::Clip;
use crate::policy::contract::{
    sha256_hex, ActionSpec, Block, BodySpec, Contract, ObservationSpec, OnnxSpec, Rates,
    ReferenceSpec, Results, FORMAT, ONNX_FILE, VERSION,
};
use prost::Message;
use tract_onnx::pb;

/// ONNX opset of exported graphs.
pub const OPSET: i64 = 17;
/// Input tensor name.
pub const INPUT: &str = "observation";
/// Output tensor name.
pub const OUTPUT: &str = "action";

fn tensor(name: &str, dims: &[usize], data: Vec<f32>) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: pb::tensor_proto::DataType::Float as i32,
        raw_data: data.iter().flat_map(|v| v.to_le_bytes()).collect(),
        ..Default::default()
    }
}

fn value_info(name: &str, width: usize) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{dimension::Value, Dimension};
    let dim = |v| Dimension {
        value: Some(v),
        ..Default::default()
    };
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: pb::tensor_proto::DataType::Float as i32,
                shape: Some(pb::TensorShapeProto {
                    dim: vec![
                        dim(Value::DimParam("batch".into())),
                        dim(Value::DimValue(width as i64)),
                    ],
                }),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn node(op: &str, inputs: &[&str], output: &str, attrs: Vec<pb::AttributeProto>) -> pb::NodeProto {
    pb::NodeProto {
        op_type: op.into(),
        name: output.into(),
        input: inputs.iter().map(|s| s.to_string()).collect(),
        output: vec![output.into()],
        attribute: attrs,
        ..Default::default()
    }
}

fn int_attr(name: &str, v: i64) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: pb::attribute_proto::AttributeType::Int as i32,
        i: v,
        ..Default::default()
    }
}

/// The deterministic policy of `agent` as an ONNX model (serialised bytes).
pub fn onnx_bytes(agent: &Agent, doc: &str) -> Vec<u8> {
    let net = &agent.policy;
    let n_obs = net.inputs();
    let (mean, inv_std) = agent.normalizer.affine();
    let clip = agent.normalizer.clip as f32;
    let mut init = vec![
        tensor("obs_mean", &[n_obs], mean),
        tensor("obs_inv_std", &[n_obs], inv_std),
        tensor("obs_clip_min", &[], vec![-clip]),
        tensor("obs_clip_max", &[], vec![clip]),
        tensor("action_min", &[], vec![-1.0]),
        tensor("action_max", &[], vec![1.0]),
    ];
    let mut nodes = vec![
        node("Sub", &[INPUT, "obs_mean"], "centred", vec![]),
        node("Mul", &["centred", "obs_inv_std"], "scaled", vec![]),
        node(
            "Clip",
            &["scaled", "obs_clip_min", "obs_clip_max"],
            "normalised",
            vec![],
        ),
    ];
    let mut prev = "normalised".to_string();
    for (i, l) in net.layers.iter().enumerate() {
        let (w, b) = (format!("layer{i}_weight"), format!("layer{i}_bias"));
        init.push(tensor(&w, &[l.outputs, l.inputs], l.w.clone()));
        init.push(tensor(&b, &[l.outputs], l.b.clone()));
        let gemm = format!("layer{i}_linear");
        nodes.push(node(
            "Gemm",
            &[&prev, &w, &b],
            &gemm,
            vec![int_attr("transB", 1)],
        ));
        prev = if i + 1 < net.layers.len() {
            let act = format!("layer{i}_tanh");
            nodes.push(node("Tanh", &[&gemm], &act, vec![]));
            act
        } else {
            gemm
        };
    }
    nodes.push(node(
        "Clip",
        &[&prev, "action_min", "action_max"],
        OUTPUT,
        vec![],
    ));
    let model = pb::ModelProto {
        ir_version: 8,
        opset_import: vec![pb::OperatorSetIdProto {
            domain: String::new(),
            version: OPSET,
        }],
        producer_name: "signbot".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        doc_string: doc.into(),
        graph: Some(pb::GraphProto {
            name: "signbot_policy".into(),
            node: nodes,
            initializer: init,
            input: vec![value_info(INPUT, n_obs)],
            output: vec![value_info(OUTPUT, net.outputs())],
            ..Default::default()
        }),
        ..Default::default()
    };
    model.encode_to_vec()
}

/// What the contract records about the run, besides the agent.
pub struct RunFacts<'a> {
    /// Sign name.
    pub sign: &'a str,
    /// The sign file's text (hashed into the contract).
    pub sign_text: &'a str,
    /// The sign file's name relative to the contract.
    pub sign_file: &'a str,
    /// The compiled clip.
    pub clip: &'a Clip,
    /// Environment settings.
    pub env: &'a EnvConfig,
    /// Physics rate.
    pub physics_hz: f64,
    /// The training configuration (recorded as given).
    pub training: serde_yaml::Value,
    /// Scores and cost.
    pub results: Results,
}

/// The ONNX bytes and the contract that describes them.
pub fn export(agent: &Agent, model: &Model, facts: RunFacts) -> (Vec<u8>, Contract) {
    let n = model.ndofs();
    let doc = format!(
        "signbot policy for the sign `{}`: raw observation in, clipped action out; see policy.yaml",
        facts.sign
    );
    let bytes = onnx_bytes(agent, &doc);
    let contract = Contract {
        format: FORMAT.into(),
        version: VERSION,
        sign: facts.sign.into(),
        body: BodySpec {
            name: model.name.clone(),
            sha256: model.digest().to_owned(),
        },
        onnx: OnnxSpec {
            file: ONNX_FILE.into(),
            sha256: sha256_hex(&bytes),
            input: INPUT.into(),
            output: OUTPUT.into(),
            opset: OPSET,
        },
        observation: ObservationSpec {
            size: crate::imitation::env::obs_size(n, facts.env.history),
            layout: Block::layout(n, facts.env.history),
            lookahead_s: 1.0 / facts.env.policy_hz,
            history_steps: facts.env.history,
            normalisation: format!(
                "inside the graph: (x - mean) / sqrt(var + 1e-8), clipped to ±{}",
                agent.normalizer.clip
            ),
        },
        action: ActionSpec {
            mode: facts.env.action_mode,
            scale: facts.env.action_scale,
            clip: 1.0,
            joints: model.dofs().iter().map(|d| d.name.clone()).collect(),
            base: facts.env.base.clone(),
        },
        rates: Rates {
            policy_hz: facts.env.policy_hz,
            physics_hz: facts.physics_hz,
        },
        reference: ReferenceSpec {
            sign_file: facts.sign_file.into(),
            sign_sha256: sha256_hex(facts.sign_text.as_bytes()),
            fps: facts.clip.fps,
            frames: facts.clip.frames.len(),
            duration_s: facts.clip.duration(),
        },
        training: facts.training,
        results: facts.results,
    };
    (bytes, contract)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{NetArch, PpoConfig};
    use crate::train::rng::Rng;
    use tract_onnx::prelude::*;

    #[test]
    fn tract_runs_the_export_exactly_as_the_training_network() {
        let mut rng = Rng::new(5);
        let cfg = PpoConfig {
            net_arch: NetArch {
                pi: vec![24, 16],
                vf: vec![8],
            },
            action_head_gain: 1.0,
            ..PpoConfig::default()
        };
        let (n_obs, n_act, rows) = (10, 4, 64);
        let mut agent = Agent::new(n_obs, n_act, &cfg, &mut rng);
        // Statistics that make the normalisation matter (means, scales and the ±10 clip).
        let data: Vec<f32> = (0..200 * n_obs)
            .map(|i| (rng.normal() * (1 + i % 3) as f64 + (i % n_obs) as f64) as f32)
            .collect();
        agent.normalizer.update(&data, 200);
        let bytes = onnx_bytes(&agent, "test");
        let plan = crate::policy::tract_plan(&bytes, rows, n_obs).unwrap();
        let obs: Vec<f32> = (0..rows * n_obs)
            .map(|_| (rng.normal() * 8.0) as f32)
            .collect();
        let out = plan
            .run(tvec!(Tensor::from_shape(&[rows, n_obs], &obs)
                .unwrap()
                .into()))
            .unwrap();
        let got: Vec<f32> = out[0]
            .to_plain_array_view::<f32>()
            .unwrap()
            .iter()
            .copied()
            .collect();
        assert_eq!(got.len(), rows * n_act);
        let (mut worst, mut clipped) = (0.0f32, 0);
        for r in 0..rows {
            let mut want = vec![0.0; n_act];
            agent.act_deterministic(&obs[r * n_obs..(r + 1) * n_obs], &mut want);
            for (i, w) in want.iter().enumerate() {
                clipped += (w.abs() > 1.0) as usize;
                worst = worst.max((w.clamp(-1.0, 1.0) - got[r * n_act + i]).abs());
            }
        }
        assert!(worst < 1e-5, "largest difference {worst}");
        assert!(clipped > 0, "some actions exercise the output clip");
    }
}
