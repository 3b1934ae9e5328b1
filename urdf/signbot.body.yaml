# signbot's body description: which joint of urdf/signbot.urdf is which (src/model/body.rs).
format: signbot-body
version: 1
name: signbot
urdf: signbot.urdf
sides: [right, left]
# Actuator classes with their PD gains (kp N·m/rad, kd N·m·s/rad, max_torque N·m): the paper's
# gains, DeepMimic's body torque limits and the authors' 50 N·m for the hands. The joints the
# paper's model lacks (forearm roll, wrist deviation, finger abduction, thumb opposition) move
# the same light segments as the wrist and finger flexions beside them: the same actuator.
classes:
  chest: {kp: 1000.0, kd: 100.0, max_torque: 200.0, joints: ["chest_*_joint"]}
  neck: {kp: 100.0, kd: 10.0, max_torque: 50.0, joints: ["neck_*_joint"]}
  shoulder: {kp: 400.0, kd: 8.0, max_torque: 100.0, joints: ["{side}_shoulder_*_joint"]}
  elbow: {kp: 300.0, kd: 6.0, max_torque: 60.0, joints: ["{side}_elbow_joint"]}
  forearm: {kp: 50.0, kd: 0.5, max_torque: 50.0, joints: ["{side}_forearm_roll_joint"]}
  wrist: {kp: 50.0, kd: 0.5, max_torque: 50.0, joints: ["{side}_wrist_*_joint"]}
  finger: {kp: 50.0, kd: 0.5, max_torque: 50.0, joints: ["*_prox_joint", "*_inter_joint", "*_dist_joint"]}
  finger_abduction:
    kp: 50.0
    kd: 0.5
    max_torque: 50.0
    joints: ["{side}_index_abduction_joint", "{side}_middle_abduction_joint",
             "{side}_ring_abduction_joint", "{side}_little_abduction_joint"]
  thumb_opposition: {kp: 50.0, kd: 0.5, max_torque: 50.0, joints: ["{side}_thumb_opposition_joint"]}
# Revolutes that meet at one point and make one anatomical joint (compared as one rotation by
# the reward); every other joint is a group of its own.
groups:
  chest: [chest_yaw_joint, chest_pitch_joint, chest_roll_joint]
  neck: [neck_yaw_joint, neck_pitch_joint, neck_roll_joint]
  "{side}_shoulder": ["{side}_shoulder_flexion_joint", "{side}_shoulder_abduction_joint", "{side}_shoulder_rotation_joint"]
  "{side}_wrist": ["{side}_wrist_flexion_joint", "{side}_wrist_deviation_joint"]
  "{side}_index": ["{side}_index_abduction_joint", "{side}_index_prox_joint"]
  "{side}_middle": ["{side}_middle_abduction_joint", "{side}_middle_prox_joint"]
  "{side}_ring": ["{side}_ring_abduction_joint", "{side}_ring_prox_joint"]
  "{side}_little": ["{side}_little_abduction_joint", "{side}_little_prox_joint"]
  "{side}_thumb": ["{side}_thumb_opposition_joint", "{side}_thumb_prox_joint"]
# Where signs are made.
locations:
  forehead: {link: forehead}
  nose: {link: nose}
  mouth: {link: mouth}
  chin: {link: chin}
  chest: {link: sternum}
  neutral: {link: neutral_space}
  # ASL-LEX's other places (its minor locations), for the lexicon. The face points lie on
  # the head's sphere (centre 0.01 0 0.16 in head_link, radius 0.10) in the direction of each (eye 20° to the side and 10° up, cheek
  # 35° and 15° down, under the chin 60° down, the top 75° up); the torso's in front of it.
  right_eye: {link: head_link, offset: [0.1025, -0.0337, 0.1774]}
  left_eye: {link: head_link, offset: [0.1025, 0.0337, 0.1774]}
  right_cheek: {link: head_link, offset: [0.089, -0.055, 0.134]}
  left_cheek: {link: head_link, offset: [0.089, 0.055, 0.134]}
  head_top: {link: head_link, offset: [0.036, 0.0, 0.257]}
  upper_lip: {link: head_link, offset: [0.11, 0.0, 0.092]}
  under_chin: {link: head_link, offset: [0.06, 0.0, 0.03]}
  # The torso is a box 0.2 deep and 0.3 wide, from 0.01 below torso_link to 0.27 above.
  neck: {link: torso_link, offset: [0.04, 0.0, 0.27]}
  right_clavicle: {link: torso_link, offset: [0.1, -0.08, 0.24]}
  left_clavicle: {link: torso_link, offset: [0.1, 0.08, 0.24]}
  torso_mid: {link: torso_link, offset: [0.1, 0.0, 0.09]}
  torso_bottom: {link: torso_link, offset: [0.1, 0.0, 0.03]}
  waist: {link: torso_link, offset: [0.09, 0.0, -0.02]}
  right_hip: {link: torso_link, offset: [0.06, -0.13, -0.05]}
  left_hip: {link: torso_link, offset: [0.06, 0.13, -0.05]}
  # The top of the shoulder, where a hand rests on it (the shoulder location is its joint).
  right_shoulder_top: {link: torso_link, offset: [0.03, -0.15, 0.27]}
  left_shoulder_top: {link: torso_link, offset: [0.03, 0.15, 0.27]}
  "{side}_shoulder": {link: "{side}_shoulder_flexion_link"}
hands:
  "{side}":
    arm: ["{side}_shoulder_flexion_joint", "{side}_shoulder_abduction_joint",
          "{side}_shoulder_rotation_joint", "{side}_elbow_joint", "{side}_forearm_roll_joint",
          "{side}_wrist_flexion_joint", "{side}_wrist_deviation_joint"]
    sites:
      wrist: {link: "{side}_hand_link"}
      palm: {link: "{side}_palm"}
      thumb_tip: {link: "{side}_thumb_tip"}
      index_tip: {link: "{side}_index_tip"}
      middle_tip: {link: "{side}_middle_tip"}
      ring_tip: {link: "{side}_ring_tip"}
      little_tip: {link: "{side}_little_tip"}
    fingers:
      thumb: ["{side}_thumb_opposition_joint", "{side}_thumb_prox_joint", "{side}_thumb_inter_joint", "{side}_thumb_dist_joint"]
      index: ["{side}_index_abduction_joint", "{side}_index_prox_joint", "{side}_index_inter_joint", "{side}_index_dist_joint"]
      middle: ["{side}_middle_abduction_joint", "{side}_middle_prox_joint", "{side}_middle_inter_joint", "{side}_middle_dist_joint"]
      ring: ["{side}_ring_abduction_joint", "{side}_ring_prox_joint", "{side}_ring_inter_joint", "{side}_ring_dist_joint"]
      little: ["{side}_little_abduction_joint", "{side}_little_prox_joint", "{side}_little_inter_joint", "{side}_little_dist_joint"]
