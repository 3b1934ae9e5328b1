# The contract of policy.onnx, the learned policy for the sign `snow`.
# Written by `signbot train`; the node checks every field when it loads the policy.
format: signbot-policy
version: 1
sign: snow
body:
  name: g1
  sha256: 0ecc775b047dcf250fb97a7d151318768630cf61eff2479a9b9de87c3c47a94c
onnx:
  file: policy.onnx
  sha256: 2f5d283c595a09b42c99fb832e3579be78a45fbacbfa7809f372b10b86f2b740
  input: observation
  output: action
  opset: 17
observation:
  size: 432
  layout:
  - name: phase_sin_cos
    size: 2
  - name: joint_positions
    size: 43
  - name: joint_velocities
    size: 43
  - name: reference_positions
    size: 43
  - name: reference_positions_lookahead
    size: 43
  - name: tracking_error_history
    size: 129
  - name: action_history
    size: 129
  lookahead_s: 0.03333333333333333
  history_steps: 3
  normalisation: 'inside the graph: (x - mean) / sqrt(var + 1e-8), clipped to ±10'
action:
  mode: residual
  scale: 0.1
  clip: 1.0
  joints:
  - left_hip_pitch_joint
  - left_hip_roll_joint
  - left_hip_yaw_joint
  - left_knee_joint
  - left_ankle_pitch_joint
  - left_ankle_roll_joint
  - right_hip_pitch_joint
  - right_hip_roll_joint
  - right_hip_yaw_joint
  - right_knee_joint
  - right_ankle_pitch_joint
  - right_ankle_roll_joint
  - waist_yaw_joint
  - waist_roll_joint
  - waist_pitch_joint
  - left_shoulder_pitch_joint
  - left_shoulder_roll_joint
  - left_shoulder_yaw_joint
  - left_elbow_joint
  - left_wrist_roll_joint
  - left_wrist_pitch_joint
  - left_wrist_yaw_joint
  - left_hand_thumb_0_joint
  - left_hand_thumb_1_joint
  - left_hand_thumb_2_joint
  - left_hand_middle_0_joint
  - left_hand_middle_1_joint
  - left_hand_index_0_joint
  - left_hand_index_1_joint
  - right_shoulder_pitch_joint
  - right_shoulder_roll_joint
  - right_shoulder_yaw_joint
  - right_elbow_joint
  - right_wrist_roll_joint
  - right_wrist_pitch_joint
  - right_wrist_yaw_joint
  - right_hand_thumb_0_joint
  - right_hand_thumb_1_joint
  - right_hand_thumb_2_joint
  - right_hand_middle_0_joint
  - right_hand_middle_1_joint
  - right_hand_index_0_joint
  - right_hand_index_1_joint
rates:
  policy_hz: 30.0
  physics_hz: 240.0
reference:
  sign_file: sign.toml
  sign_sha256: a68bf8c038cad749f14a8afddbb24f6379e7bf000e3dd85b212918ef61da3977
  fps: 60.0
  frames: 168
  duration_s: 2.8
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
    action_scale: 0.1
    episode_steps: 2000
    termination_reward: 0.3
    base:
      targets: interpolated
      target_velocity: reference
    history: 3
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
  total_timesteps: 1000000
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
  score: 1732.2004220887861
  retarget_score: 1730.8443823729601
  robots:
  - robot: described
    score: 1732.2004220887861
    retarget_score: 1730.8443823729601
  - robot: stiff
    score: 1882.6581407642145
    retarget_score: 1882.620757927872
  - robot: soft
    score: 1447.7506846975773
    retarget_score: 1446.5230405535096
  - robot: lag
    score: 1966.9898775239678
    retarget_score: 1966.6520064196964
  initial_score: 1756.6621747115912
  final_score: 1797.2505775101286
  steps: 2000
  samples: 999424
  wall_s: 94.097344496
  best_update: 5
  seed: 0
