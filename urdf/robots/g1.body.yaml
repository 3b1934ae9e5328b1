# Body description of the Unitree G1 (29 DoF) with Dex3-1 hands (g1.urdf, from PyPI
# example-robot-data 6.0.0, BSD-3-Clause; see NOTICE.md): which joint is which. Gains are a
# model of the robot's joint position controllers for signbot's simulation, each class's
# torque within the URDF's effort limits. The robot signs standing with its pelvis fixed:
# the legs are held. Dex3-1 has a thumb and two fingers (index, middle) and no finger
# abduction: handshapes that need the ring or little finger cannot be formed on it.
format: signbot-body
version: 1
name: g1
urdf: g1.urdf
sides: [right, left]
classes:
  leg: {kp: 150.0, kd: 4.0, max_torque: 35.0, joints: ["{side}_hip_*_joint", "{side}_knee_joint", "{side}_ankle_*_joint"]}
  chest: {kp: 150.0, kd: 4.0, max_torque: 35.0, joints: ["waist_*_joint"]}
  shoulder: {kp: 100.0, kd: 2.0, max_torque: 25.0, joints: ["{side}_shoulder_*_joint"]}
  elbow: {kp: 100.0, kd: 2.0, max_torque: 25.0, joints: ["{side}_elbow_joint"]}
  # Wrist roll turns about the forearm's axis: pronation and supination.
  forearm: {kp: 40.0, kd: 0.8, max_torque: 25.0, joints: ["{side}_wrist_roll_joint"]}
  wrist: {kp: 20.0, kd: 0.4, max_torque: 5.0, joints: ["{side}_wrist_pitch_joint", "{side}_wrist_yaw_joint"]}
  finger:
    kp: 3.0
    kd: 0.05
    max_torque: 1.4
    joints: ["{side}_hand_thumb_1_joint", "{side}_hand_thumb_2_joint", "{side}_hand_index_*_joint",
             "{side}_hand_middle_*_joint"]
  thumb_opposition: {kp: 3.0, kd: 0.05, max_torque: 2.4, joints: ["{side}_hand_thumb_0_joint"]}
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
