# The contract of policy.onnx, the learned policy for the sign `yes`.
# Written by `signbot train`; the node checks every field when it loads the policy.
format: signbot-policy
version: 1
sign: yes
body:
  name: g1
  sha256: aeaa1933dfe2f30f99cf33d1235469fbc83303304e0c8f9172ac235931f7fa1b
onnx:
  file: policy.onnx
  sha256: 44967f721818dc45f86753a16f32178ba3d92dc7503fcec7c14892facdc88df1
  input: observation
  output: action
  opset: 17
observation:
  size: 174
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
  lookahead_s: 0.03333333333333333
  normalisation: 'inside the graph: (x - mean) / sqrt(var + 1e-8), clipped to ±10'
action:
  mode: residual
  scale: 0.05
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
  sign_sha256: 0096ccc6f1660cb2aaf8a96b4601458b1542e37cd7193ca57ccc42007b9abaa0
  fps: 60.0
  frames: 131
  duration_s: 2.183333333333333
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
  total_timesteps: 2000000
  n_envs: 2
  seed: 0
  eval_every: 5
results:
  score: 1984.931583548715
  retarget_score: 1821.128865983796
  initial_score: 1821.128865983796
  final_score: 1984.8946828229093
  steps: 2000
  samples: 1998848
  wall_s: 392.793664814
  best_update: 485
  seed: 0
