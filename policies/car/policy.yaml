# The contract of policy.onnx, the learned policy for the sign `car`.
# Written by `signbot train`; the node checks every field when it loads the policy.
format: signbot-policy
version: 1
sign: car
body:
  name: signbot
  sha256: 6f94f7f0ecaa503727c50406f870391725716b1b36544e11ae5dd55dc4743763
onnx:
  file: policy.onnx
  sha256: 2240cbd9b50bc5acaa5b6c49854fd32bacc2f7f5efefa7f7eea3eb9e67d8f124
  input: observation
  output: action
  opset: 17
observation:
  size: 242
  layout:
  - name: phase_sin_cos
    size: 2
  - name: joint_positions
    size: 60
  - name: joint_velocities
    size: 60
  - name: reference_positions
    size: 60
  - name: reference_positions_lookahead
    size: 60
  lookahead_s: 0.03333333333333333
  normalisation: 'inside the graph: (x - mean) / sqrt(var + 1e-8), clipped to ±10'
action:
  mode: residual
  scale: 0.05
  clip: 1.0
  joints:
  - chest_yaw_joint
  - chest_pitch_joint
  - chest_roll_joint
  - neck_yaw_joint
  - neck_pitch_joint
  - neck_roll_joint
  - right_shoulder_flexion_joint
  - right_shoulder_abduction_joint
  - right_shoulder_rotation_joint
  - right_elbow_joint
  - right_forearm_roll_joint
  - right_wrist_flexion_joint
  - right_wrist_deviation_joint
  - right_index_abduction_joint
  - right_index_prox_joint
  - right_index_inter_joint
  - right_index_dist_joint
  - right_middle_abduction_joint
  - right_middle_prox_joint
  - right_middle_inter_joint
  - right_middle_dist_joint
  - right_ring_abduction_joint
  - right_ring_prox_joint
  - right_ring_inter_joint
  - right_ring_dist_joint
  - right_little_abduction_joint
  - right_little_prox_joint
  - right_little_inter_joint
  - right_little_dist_joint
  - right_thumb_opposition_joint
  - right_thumb_prox_joint
  - right_thumb_inter_joint
  - right_thumb_dist_joint
  - left_shoulder_flexion_joint
  - left_shoulder_abduction_joint
  - left_shoulder_rotation_joint
  - left_elbow_joint
  - left_forearm_roll_joint
  - left_wrist_flexion_joint
  - left_wrist_deviation_joint
  - left_index_abduction_joint
  - left_index_prox_joint
  - left_index_inter_joint
  - left_index_dist_joint
  - left_middle_abduction_joint
  - left_middle_prox_joint
  - left_middle_inter_joint
  - left_middle_dist_joint
  - left_ring_abduction_joint
  - left_ring_prox_joint
  - left_ring_inter_joint
  - left_ring_dist_joint
  - left_little_abduction_joint
  - left_little_prox_joint
  - left_little_inter_joint
  - left_little_dist_joint
  - left_thumb_opposition_joint
  - left_thumb_prox_joint
  - left_thumb_inter_joint
  - left_thumb_dist_joint
rates:
  policy_hz: 30.0
  physics_hz: 240.0
reference:
  sign_file: built-in lexicon/asl-lex/car/sign.toml
  sign_sha256: c98d3a9b2f49eb410f8ffd7139d36103aab7d93ed0f52a18080d93830fe5cbd5
  fps: 60.0
  frames: 136
  duration_s: 2.2666666666666666
training:
  ppo:
    learning_rate: 0.0001
    n_steps: 2048
    batch_size: 512
    n_epochs: 5
    gamma: 0.95
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    target_kl: 0.02
    net_arch:
      pi:
      - 128
      - 128
      vf:
      - 128
      - 128
    log_std_init: -1.0
    ortho_init: true
    action_head_gain: 0.0
  env:
    policy_hz: 30.0
    action_mode: residual
    action_scale: 0.05
    episode_steps: 2000
    termination_reward: 0.3
    base:
      targets: interpolated
      target_velocity: reference
  total_timesteps: 2000000
  n_envs: 2
  seed: 0
  eval_every: 5
  robots:
    history: 3
    action_scale: 0.1
    randomise:
      gains: 3.0
      unpublished_gains: 4.0
      armature: 2.0
      friction: 2.0
      mass: 0.15
      com_m: 0.01
      command_latency_s:
      - 0.0
      - 0.03
      state_latency_s:
      - 0.0
      - 0.03
      kinematic: 0.5
      kinematic_lag_s:
      - 0.0
      - 0.03
      position_noise: 0.002
      velocity_noise: 0.05
results:
  score: 1999.1119768002443
  retarget_score: 1994.0240168972323
  initial_score: 1994.0240168972323
  final_score: 1999.111976719465
  steps: 2000
  samples: 1998848
  wall_s: 171.921267414
  best_update: 487
  seed: 0
