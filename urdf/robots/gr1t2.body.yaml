# Body description of the Fourier GR1T2 with Fourier 12-DoF hands (gr1t2.urdf, from PyPI
# fourier-robot-descriptions 0.2.7, Apache-2.0; see NOTICE.md): which joint is which.
# `servo` and the classes say how the robot's joint servos run (gains, motor data), each
# class's torque within the URDF's effort limits. The robot signs standing with its
# pelvis (base_link) fixed: the legs are held.
format: signbot-body
version: 1
name: gr1t2
urdf: gr1t2.urdf
sides: [right, left]
# The URDF states effort 0 and velocity 0 for every hand joint; these are assumed for the
# Fourier hand's small linear actuators.
limits:
  "{S}_*_joint": {effort: 1.0, velocity: 5.0}
# The robot's own joint servo (what signbot's simulation of this body runs, and what training
# randomises around):
# - gains: Fourier's FFTAI/Wiki-GRx-Gym gr1t1_config.py (GR1T2Cfg inherits it), the same as
#   FFTAI/Wiki-GRx-Deploy tools/pd_conversion.py: hips and knee 200/11 (hip roll 251.6/14.7, hip
#   yaw 362.5/10.1), waist 362.5/10.1, head 10/1, shoulder pitch and roll 92.85/2.575, shoulder
#   yaw and elbow 112.06/3.1, wrists 10/1; one class takes the values of its first joint.
# - armature and damping: Fourier's FFTAI/Wiki-MJCF gr1t2.xml sets armature 0.1 kg m^2 and
#   damping 1 N m s/rad on every joint, and no friction loss. Fourier publishes no measured rotor
#   inertia or friction, and nothing at all for the hand (gains, armature 0.001 here are assumed),
#   so training randomises them wider.
# - rates: Fourier's GR1T2 server configs (FFTAI/fourier-grx-client config_GR1_T2.yaml) run
#   control at 100 Hz; the actuators' own position loop runs faster at an unpublished rate,
#   500 Hz here. Latencies are not published: one 10 ms control period each way is assumed.
servo:
  rate_hz: 500.0
  velocity_feedforward: false
  command_latency_s: 0.01
  state_latency_s: 0.01
  state_rate_hz: 100.0
  source: "Fourier FFTAI/Wiki-GRx-Gym, Wiki-GRx-Deploy, Wiki-MJCF, fourier-grx-client (see the comment above)"
classes:
  leg: {kp: 200.0, kd: 11.0, max_torque: 40.0, armature: 0.1, viscous_friction: 1.0,
        joints: ["{side}_hip_*_joint", "{side}_knee_pitch_joint", "{side}_ankle_*_joint"]}
  chest: {kp: 362.52, kd: 10.08, max_torque: 60.0, armature: 0.1, viscous_friction: 1.0, joints: ["waist_*_joint"]}
  neck: {kp: 10.0, kd: 1.0, max_torque: 5.0, armature: 0.1, viscous_friction: 1.0, joints: ["head_*_joint"]}
  shoulder: {kp: 92.85, kd: 2.575, max_torque: 30.0, armature: 0.1, viscous_friction: 1.0,
             joints: ["{side}_shoulder_*_joint"]}
  elbow: {kp: 112.06, kd: 3.1, max_torque: 30.0, armature: 0.1, viscous_friction: 1.0, joints: ["{side}_elbow_pitch_joint"]}
  # Wrist yaw turns about the forearm's axis: pronation and supination.
  forearm: {kp: 10.0, kd: 1.0, max_torque: 13.0, armature: 0.1, viscous_friction: 1.0, joints: ["{side}_wrist_yaw_joint"]}
  wrist: {kp: 10.0, kd: 1.0, max_torque: 5.0, armature: 0.1, viscous_friction: 1.0,
          joints: ["{side}_wrist_roll_joint", "{side}_wrist_pitch_joint"]}
  finger:
    kp: 5.0
    kd: 0.1
    max_torque: 1.0
    armature: 0.001
    published: false
    joints: ["{S}_thumb_proximal_pitch_joint", "{S}_thumb_distal_joint", "{S}_*_proximal_joint",
             "{S}_*_intermediate_joint"]
  finger_abduction: {kp: 5.0, kd: 0.1, max_torque: 1.0, armature: 0.001, published: false,
                     joints: ["{S}_index_metacarpal_joint"]}
  thumb_opposition: {kp: 5.0, kd: 0.1, max_torque: 1.0, armature: 0.001, published: false,
                     joints: ["{S}_thumb_proximal_yaw_joint"]}
groups:
  waist: [waist_yaw_joint, waist_pitch_joint, waist_roll_joint]
  head: [head_roll_joint, head_pitch_joint, head_yaw_joint]
  "{side}_shoulder": ["{side}_shoulder_pitch_joint", "{side}_shoulder_roll_joint", "{side}_shoulder_yaw_joint"]
  "{side}_wrist": ["{side}_wrist_roll_joint", "{side}_wrist_pitch_joint"]
  "{side}_hip": ["{side}_hip_roll_joint", "{side}_hip_yaw_joint", "{side}_hip_pitch_joint"]
  "{side}_ankle": ["{side}_ankle_pitch_joint", "{side}_ankle_roll_joint"]
# The face from the head's collision sphere (centre 0.018 0 0.094 in head_yaw_link, radius
# 0.119): points on its front. The URDF has no face landmarks.
locations:
  forehead: {link: head_yaw_link, offset: [0.125, 0.0, 0.14]}
  nose: {link: head_yaw_link, offset: [0.137, 0.0, 0.094]}
  mouth: {link: head_yaw_link, offset: [0.128, 0.0, 0.06]}
  chin: {link: head_yaw_link, offset: [0.115, 0.0, 0.03]}
  chest: {link: torso_link, offset: [0.12, 0.0, 0.16]}
  neutral: {link: torso_link, offset: [0.35, 0.0, 0.12]}
  # ASL-LEX's other places (its minor locations), for the lexicon. The face points lie on
  # the head's sphere (its collision sphere above) in the direction of each (eye 20° to the side and 10° up, cheek
  # 35° and 15° down, under the chin 60° down, the top 75° up); the torso's in front of it.
  right_eye: {link: head_yaw_link, offset: [0.128, -0.040, 0.115]}
  left_eye: {link: head_yaw_link, offset: [0.128, 0.040, 0.115]}
  right_cheek: {link: head_yaw_link, offset: [0.112, -0.066, 0.063]}
  left_cheek: {link: head_yaw_link, offset: [0.112, 0.066, 0.063]}
  head_top: {link: head_yaw_link, offset: [0.049, 0.0, 0.209]}
  upper_lip: {link: head_yaw_link, offset: [0.133, 0.0, 0.077]}
  under_chin: {link: head_yaw_link, offset: [0.078, 0.0, -0.01]}
  # The torso has no collision surface in the URDF: estimated from the chest above and the
  # head's base (head_yaw_link 0.196 above torso_link).
  neck: {link: torso_link, offset: [0.06, 0.0, 0.175]}
  right_clavicle: {link: torso_link, offset: [0.10, -0.07, 0.14]}
  left_clavicle: {link: torso_link, offset: [0.10, 0.07, 0.14]}
  torso_mid: {link: torso_link, offset: [0.13, 0.0, 0.06]}
  torso_bottom: {link: torso_link, offset: [0.13, 0.0, -0.01]}
  waist: {link: torso_link, offset: [0.12, 0.0, -0.06]}
  right_hip: {link: torso_link, offset: [0.07, -0.12, -0.14]}
  left_hip: {link: torso_link, offset: [0.07, 0.12, -0.14]}
  # The top of the shoulder, 7 cm above its joint (estimated).
  right_shoulder_top: {link: torso_link, offset: [0.05, -0.12, 0.10]}
  left_shoulder_top: {link: torso_link, offset: [0.05, 0.12, 0.10]}
  "{side}_shoulder": {link: "{side}_upper_arm_pitch_link"}
hands:
  "{side}":
    arm: ["{side}_shoulder_pitch_joint", "{side}_shoulder_roll_joint", "{side}_shoulder_yaw_joint",
          "{side}_elbow_pitch_joint", "{side}_wrist_yaw_joint", "{side}_wrist_roll_joint",
          "{side}_wrist_pitch_joint"]
    sites:
      wrist: {link: "{S}_hand_base_link"}
      palm: {link: "{S}_hand_base_link", offset: [0.0, 0.0, -0.09]}
      thumb_tip: {link: "{S}_thumb_tip_link"}
      index_tip: {link: "{S}_index_tip_link"}
      middle_tip: {link: "{S}_middle_tip_link"}
      ring_tip: {link: "{S}_ring_tip_link"}
      little_tip: {link: "{S}_pinky_tip_link"}
    # Both hands as signbot's: fingers along -z, thumb toward +x (from the tips' positions at zero).
    axes: {fingers: [0.0, 0.0, -1.0], thumb: [1.0, 0.0, 0.0]}
    fingers:
      thumb: ["{S}_thumb_proximal_yaw_joint", "{S}_thumb_proximal_pitch_joint", "{S}_thumb_distal_joint"]
      index: ["{S}_index_metacarpal_joint", "{S}_index_proximal_joint", "{S}_index_intermediate_joint"]
      middle: ["{S}_middle_proximal_joint", "{S}_middle_intermediate_joint"]
      ring: ["{S}_ring_proximal_joint", "{S}_ring_intermediate_joint"]
      little: ["{S}_pinky_proximal_joint", "{S}_pinky_intermediate_joint"]
    # The hand's linkages, as the package's 6-DoF description of the same hand states them
    # (gr1t2_fourier_hand_6dof.urdf, <mimic>); this 12-DoF URDF leaves them out.
    couplings:
      "{S}_thumb_distal_joint": {joint: "{S}_thumb_proximal_pitch_joint", ratio: 1.06}
      "{S}_index_intermediate_joint": {joint: "{S}_index_proximal_joint", ratio: 0.975}
      "{S}_middle_intermediate_joint": {joint: "{S}_middle_proximal_joint", ratio: 0.975}
      "{S}_ring_intermediate_joint": {joint: "{S}_ring_proximal_joint", ratio: 0.975}
      "{S}_pinky_intermediate_joint": {joint: "{S}_pinky_proximal_joint", ratio: 0.975}
