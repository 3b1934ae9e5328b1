# The contract of policy.onnx, the learned policy for the sign `father`.
# Written by `signbot train`; the node checks every field when it loads the policy.
format: signbot-policy
version: 1
sign: father
body:
  name: gr1t2
  sha256: 5d70f8ca6eefe16172853dc5c50cc82d29bc8c115c2dfe1b7283a37d1fd710d8
onnx:
  file: policy.onnx
  sha256: 46be4e6e843b85511f00dbd4bfbb37b6b82b32e50db8c7e32e1f231d5e03cf8f
  input: observation
  output: action
  opset: 17
observation:
  size: 562
  layout:
  - name: phase_sin_cos
    size: 2
  - name: joint_positions
    size: 56
  - name: joint_velocities
    size: 56
  - name: reference_positions
    size: 56
  - name: reference_positions_lookahead
    size: 56
  - name: tracking_error_history
    size: 168
  - name: action_history
    size: 168
  lookahead_s: 0.03333333333333333
  history_steps: 3
  normalisation: 'inside the graph: (x - mean) / sqrt(var + 1e-8), clipped to ±10'
action:
  mode: residual
  scale: 0.1
  clip: 1.0
  joints:
  - left_hip_roll_joint
  - left_hip_yaw_joint
  - left_hip_pitch_joint
  - left_knee_pitch_joint
  - left_ankle_pitch_joint
  - left_ankle_roll_joint
  - right_hip_roll_joint
  - right_hip_yaw_joint
  - right_hip_pitch_joint
  - right_knee_pitch_joint
  - right_ankle_pitch_joint
  - right_ankle_roll_joint
  - waist_yaw_joint
  - waist_pitch_joint
  - waist_roll_joint
  - left_shoulder_pitch_joint
  - left_shoulder_roll_joint
  - left_shoulder_yaw_joint
  - left_elbow_pitch_joint
  - left_wrist_yaw_joint
  - left_wrist_roll_joint
  - left_wrist_pitch_joint
  - right_shoulder_pitch_joint
  - right_shoulder_roll_joint
  - right_shoulder_yaw_joint
  - right_elbow_pitch_joint
  - right_wrist_yaw_joint
  - right_wrist_roll_joint
  - right_wrist_pitch_joint
  - head_roll_joint
  - head_pitch_joint
  - head_yaw_joint
  - L_thumb_proximal_yaw_joint
  - L_thumb_proximal_pitch_joint
  - L_thumb_distal_joint
  - L_index_metacarpal_joint
  - L_index_proximal_joint
  - L_index_intermediate_joint
  - L_middle_proximal_joint
  - L_middle_intermediate_joint
  - L_ring_proximal_joint
  - L_ring_intermediate_joint
  - L_pinky_proximal_joint
  - L_pinky_intermediate_joint
  - R_thumb_proximal_yaw_joint
  - R_thumb_proximal_pitch_joint
  - R_thumb_distal_joint
  - R_index_metacarpal_joint
  - R_index_proximal_joint
  - R_index_intermediate_joint
  - R_middle_proximal_joint
  - R_middle_intermediate_joint
  - R_ring_proximal_joint
  - R_ring_intermediate_joint
  - R_pinky_proximal_joint
  - R_pinky_intermediate_joint
  base:
    targets: interpolated
    target_velocity: reference
    servo_lead: true
rates:
  policy_hz: 30.0
  physics_hz: 240.0
reference:
  sign_file: sign.toml
  sign_sha256: 0394f3bc720ca979499962cab940f5b2ad095136c03bb83c69bb7055db096777
  fps: 60.0
  frames: 150
  duration_s: 2.5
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
      servo_lead: true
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
  score: 1851.9627422102237
  retarget_score: 1804.6514873972442
  robots:
  - robot: described
    score: 1851.9627422102237
    retarget_score: 1804.6514873972442
  - robot: stiff
    score: 1937.1875259579813
    retarget_score: 1933.2739824461828
  - robot: soft
    score: 1567.376052791497
    retarget_score: 1467.661761550485
  - robot: lag
    score: 1856.742210037884
    retarget_score: 1855.215514507595
  initial_score: 1765.1009797907648
  final_score: 1812.2476541884912
  steps: 2000
  samples: 999424
  wall_s: 160.408771289
  best_update: 125
  seed: 0
