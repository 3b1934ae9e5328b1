# Body description of the Unitree G1 (29 DoF) with Dex3-1 hands (g1.urdf, from PyPI
# example-robot-data 6.0.0, BSD-3-Clause; see NOTICE.md): which joint is which, and how the
# robot's joint servos run (`servo` and each class's gains and motor data, each class's
# torque within the URDF's effort limits). The robot signs standing with its pelvis fixed:
# the legs are held. Dex3-1 has a thumb and two fingers (index, middle) and no finger
# abduction: handshapes that need the ring or little finger cannot be formed on it.
format: signbot-body
version: 1
name: g1
urdf: g1.urdf
sides: [right, left]
# The robot's own joint servo, as Unitree runs it under its low-level interface (what signbot's
# simulation of this body runs, and what training randomises around):
# - rate: unitreerobotics/unitree_sdk2 example/g1/low_level/g1_ankle_swing_example.cpp and
#   unitree_ros2's g1 low-level example command every 2 ms (500 Hz); `lowstate` streams at 500 Hz.
# - gains: unitreerobotics/unitree_rl_gym deploy/deploy_real/configs/g1.yaml (legs: hips 100/2,
#   knee 150/4, ankles 40/2; waist 300/3; arm 100,100,50,50,20,20,20 / 2,2,2,2,1,1,1 from
#   shoulder pitch to wrist yaw); one class takes the values of its first joint.
# - armature (reflected rotor inertia, kg m^2): HybridRobotics/whole_body_tracking (BeyondMimic)
#   robots/g1.py, the same in mujocolab/mjlab's g1_constants.py: motor 5020 0.003609725 (shoulders,
#   elbow, wrist roll), 4010 0.00425 (wrist pitch, yaw), 7520-14 0.01017752 (hip pitch and yaw, waist
#   yaw), 7520-22 0.025101925 (hip roll, knee), two 5020s for the ankles and waist roll, pitch.
# - friction: unitreerobotics/unitree_mujoco g1_29dof.xml joint defaults (frictionloss 0.2 N m,
#   0.1 on the wrists; damping 0.05 N m s/rad).
# - Dex3-1 hand: kp 1.5, kd 0.2 from unitreerobotics/xr_teleoperate robot_hand_unitree.py;
#   armature 0.001 and damping 0.01 from unitree_mujoco's g1_29dof_dex3.xml, a simulation model:
#   nothing measured on the hand is published, so training randomises it wider.
# - latencies: none published; one 2 ms cycle each way is assumed.
servo:
  rate_hz: 500.0
  velocity_feedforward: false
  command_latency_s: 0.002
  state_latency_s: 0.002
  state_rate_hz: 500.0
  source: "Unitree unitree_sdk2/unitree_rl_gym/unitree_mujoco/xr_teleoperate, BeyondMimic g1.py (see the comment above)"
classes:
  leg: {kp: 100.0, kd: 2.0, max_torque: 35.0, armature: 0.01017752, coulomb_friction: 0.2, viscous_friction: 0.05,
        joints: ["{side}_hip_*_joint", "{side}_knee_joint", "{side}_ankle_*_joint"]}
  chest: {kp: 300.0, kd: 3.0, max_torque: 35.0, armature: 0.01017752, coulomb_friction: 0.2, viscous_friction: 0.05,
          joints: ["waist_*_joint"]}
  shoulder: {kp: 100.0, kd: 2.0, max_torque: 25.0, armature: 0.003609725, coulomb_friction: 0.2, viscous_friction: 0.05,
             joints: ["{side}_shoulder_*_joint"]}
  elbow: {kp: 50.0, kd: 2.0, max_torque: 25.0, armature: 0.003609725, coulomb_friction: 0.2, viscous_friction: 0.05,
          joints: ["{side}_elbow_joint"]}
  # Wrist roll turns about the forearm's axis: pronation and supination.
  forearm: {kp: 20.0, kd: 1.0, max_torque: 25.0, armature: 0.003609725, coulomb_friction: 0.1, viscous_friction: 0.05,
            joints: ["{side}_wrist_roll_joint"]}
  wrist: {kp: 20.0, kd: 1.0, max_torque: 5.0, armature: 0.00425, coulomb_friction: 0.1, viscous_friction: 0.05,
          joints: ["{side}_wrist_pitch_joint", "{side}_wrist_yaw_joint"]}
  finger:
    kp: 1.5
    kd: 0.2
    max_torque: 1.4
    armature: 0.001
    viscous_friction: 0.01
    published: false
    joints: ["{side}_hand_thumb_1_joint", "{side}_hand_thumb_2_joint", "{side}_hand_index_*_joint",
             "{side}_hand_middle_*_joint"]
  thumb_opposition: {kp: 1.5, kd: 0.2, max_torque: 2.4, armature: 0.001, viscous_friction: 0.01, published: false,
                     joints: ["{side}_hand_thumb_0_joint"]}
groups:
  waist: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
  "{side}_shoulder": ["{side}_shoulder_pitch_joint", "{side}_shoulder_roll_joint", "{side}_shoulder_yaw_joint"]
  "{side}_wrist": ["{side}_wrist_pitch_joint", "{side}_wrist_yaw_joint"]
  "{side}_hip": ["{side}_hip_pitch_joint", "{side}_hip_roll_joint", "{side}_hip_yaw_joint"]
  "{side}_ankle": ["{side}_ankle_pitch_joint", "{side}_ankle_roll_joint"]
# The face, estimated from the head's centre of mass (0.005 0 0.45 in head_link): the URDF
# has no face landmarks and its head is a mesh.
locations:
  forehead: {link: head_link, offset: [0.09, 0.0, 0.49]}
  nose: {link: head_link, offset: [0.1, 0.0, 0.45]}
  mouth: {link: head_link, offset: [0.09, 0.0, 0.42]}
  chin: {link: head_link, offset: [0.075, 0.0, 0.39]}
  chest: {link: torso_link, offset: [0.1, 0.0, 0.2]}
  neutral: {link: torso_link, offset: [0.33, 0.0, 0.15]}
  # ASL-LEX's other places (its minor locations), for the lexicon. The face points lie on
  # the head's sphere (centre 0.005 0 0.45 in head_link, radius 0.095: the nose's distance from it) in the direction of each (eye 20° to the side and 10° up, cheek
  # 35° and 15° down, under the chin 60° down, the top 75° up); the torso's in front of it.
  right_eye: {link: head_link, offset: [0.093, -0.032, 0.467]}
  left_eye: {link: head_link, offset: [0.093, 0.032, 0.467]}
  right_cheek: {link: head_link, offset: [0.080, -0.053, 0.425]}
  left_cheek: {link: head_link, offset: [0.080, 0.053, 0.425]}
  head_top: {link: head_link, offset: [0.030, 0.0, 0.542]}
  upper_lip: {link: head_link, offset: [0.095, 0.0, 0.435]}
  under_chin: {link: head_link, offset: [0.053, 0.0, 0.368]}
  # The torso is a mesh: estimated from the chest above and the shoulders (0.248 above
  # torso_link).
  neck: {link: torso_link, offset: [0.04, 0.0, 0.31]}
  right_clavicle: {link: torso_link, offset: [0.07, -0.06, 0.27]}
  left_clavicle: {link: torso_link, offset: [0.07, 0.06, 0.27]}
  torso_mid: {link: torso_link, offset: [0.1, 0.0, 0.1]}
  torso_bottom: {link: torso_link, offset: [0.1, 0.0, 0.04]}
  waist: {link: torso_link, offset: [0.09, 0.0, 0.0]}
  right_hip: {link: torso_link, offset: [0.05, -0.11, -0.06]}
  left_hip: {link: torso_link, offset: [0.05, 0.11, -0.06]}
  # The top of the shoulder, 4 cm above its joint (estimated).
  right_shoulder_top: {link: torso_link, offset: [0.03, -0.11, 0.29]}
  left_shoulder_top: {link: torso_link, offset: [0.03, 0.11, 0.29]}
  "{side}_shoulder": {link: "{side}_shoulder_pitch_link"}
# Fingertips: the distal phalanges are meshes; each tip is put 0.05 m along the phalanx
# (twice its centre of mass, which lies mid-phalanx).
# Dex3-1 in its wrist link's frame: the fingers point +x and the index is on the +z side,
# toward the thumb (from the tips' positions at zero); the palm faces +y on the right hand.
hands:
  right:
    arm: [right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint,
          right_elbow_joint, right_wrist_roll_joint, right_wrist_pitch_joint, right_wrist_yaw_joint]
    sites:
      wrist: {link: right_wrist_yaw_link}
      palm: {link: right_hand_palm_link, offset: [0.062, 0.0, 0.0]}
      thumb_tip: {link: right_hand_thumb_2_link, offset: [0.0, 0.05, 0.0]}
      index_tip: {link: right_hand_index_1_link, offset: [0.05, 0.0, 0.0]}
      middle_tip: {link: right_hand_middle_1_link, offset: [0.05, 0.0, 0.0]}
    axes: {fingers: [1.0, 0.0, 0.0], thumb: [0.0, 0.0, 1.0]}
    fingers:
      thumb: [right_hand_thumb_0_joint, right_hand_thumb_1_joint, right_hand_thumb_2_joint]
      index: [right_hand_index_0_joint, right_hand_index_1_joint]
      middle: [right_hand_middle_0_joint, right_hand_middle_1_joint]
  left:
    arm: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint,
          left_elbow_joint, left_wrist_roll_joint, left_wrist_pitch_joint, left_wrist_yaw_joint]
    sites:
      wrist: {link: left_wrist_yaw_link}
      palm: {link: left_hand_palm_link, offset: [0.062, 0.0, 0.0]}
      thumb_tip: {link: left_hand_thumb_2_link, offset: [0.0, -0.05, 0.0]}
      index_tip: {link: left_hand_index_1_link, offset: [0.05, 0.0, 0.0]}
      middle_tip: {link: left_hand_middle_1_link, offset: [0.05, 0.0, 0.0]}
    axes: {fingers: [1.0, 0.0, 0.0], thumb: [0.0, 0.0, 1.0]}
    fingers:
      thumb: [left_hand_thumb_0_joint, left_hand_thumb_1_joint, left_hand_thumb_2_joint]
      index: [left_hand_index_0_joint, left_hand_index_1_joint]
      middle: [left_hand_middle_0_joint, left_hand_middle_1_joint]
