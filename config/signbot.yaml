# signbot parameters (ROS 2 parameters-file format). Every value here is also the built-in
# default, so this file documents them; a test checks the two agree.
signbot:
  ros__parameters:
    sim:
      engine: articulated    # articulated (signbot's sparse solver) or rapier (rapier3d multibody)
      physics_hz: 240.0      # the paper's PyBullet rate
      substeps: 1            # substeps per physics step
      gravity: 9.81          # m/s², along -Z
      joint_limits: true     # URDF position limits as hard stops (PD gains: the body description, urdf/signbot.body.yaml)
      pd: implicit           # implicit (kp·dt² + kd·dt join each joint's inertia) or stable_pd (PyBullet's: kd·dt only; articulated engine)
      root_offset: [0.0, 0.0, 0.0]   # m, world x y z: where the fixed root stands relative to the motion's root
    # The paper's multiplicative reward: r = Π exp(-k_x e_x); the authors' final scales.
    reward:
      k_pb: 2.0       # body pose
      k_ph: 0.2       # hand pose
      k_vb: 0.005     # body velocity
      k_vh: 0.0001    # hand velocity
      k_ee: 40.0      # end effectors (wrists)
      k_root: 5.0     # root
      end_effectors: []    # links; empty: each hand's wrist, from the body description (signbot: right_hand_link, left_hand_link)
      end_effector_point: origin   # origin (of each end-effector link) or center_of_mass (PyBullet's link position, the authors')
      timing: after_step   # evaluations score after_step (the state after each step against the reference then) or before_step (the authors': before the action)
      reference_velocity: motion   # motion (the reference's velocities) or zero (the authors' sleeping kinematic model)
      seam: blend          # blend (a looping clip passes from its last frame to its first) or restart (DeepMimic's loop: jumps back)
    # Ideal retargeting, the baseline every policy is compared with (config/paper.yaml: the authors' harness).
    retarget:
      targets: interpolated        # interpolated (the reference at the step's end) or next_keyframe (the next keyframe's pose, held)
      target_velocity: reference   # reference (its velocity then) or zero
      servo_lead: true             # on a robot's body: each joint commanded ahead by its servo's lag, latency + (kd + viscous) / kp
      inverse_dynamics: true       # with servo_lead: through the servo's inverse instead, q + ((kd + viscous) q' + torque) / kp, the torque its links and rotor need (inertia, gravity)
      # servo: {gain: 1.0, latency_s: 0.025}   # the robot's servo as `signbot identify` measured it (or {kinematic_lag_s: 0.02, latency_s: 0.0}); unset: the body description's
    # Performing signs: blends into, between and out of signs, and request limits.
    perform:
      signs_dir: policies          # one folder per sign; the five built-in signs otherwise
      blend_time: 0.4              # shortest blend (s)
      blend_speed_fraction: 0.5    # blends use at most this share of each joint's velocity limit
      max_signs: 64                # signs per request
      max_speed: 3.0               # largest playback speed
      fault_margin: 0.5            # a target this far (rad) outside a joint's limits is a fault
      use_policies: true           # play a sign through <signs_dir>/<sign>/policy.onnx when it has one
      fingerspelling_rate: 2.5     # letters per second of a spelled word (J-O-H-N or fs-JOHN) at speed 1
      fingerspelling_transition: 0.35  # share of each letter's time spent moving into it
    # The ROS 2 node.
    node:
      joint_state_rate: 60.0       # /joint_states (Hz); bags record every tick
      diagnostics_rate: 1.0        # /diagnostics (Hz)
      status_rate: 10.0            # ~/status (Hz)
      feedback_rate: 10.0          # ~/perform action feedback (Hz)
      publish_tf: false            # true: publish /tf for every link (else run robot_state_publisher)
      service_mapping: enhanced    # enhanced (rmw_fastrtps, ROS default) or cyclone (rmw_cyclonedds_cpp)
    # A real robot under the loop (`signbot serve --plant ros`): no local physics; joint states
    # in, position commands out to ros2_control's standard controllers.
    robot:
      joint_states_topic: /joint_states   # the robot's joint_state_broadcaster
      command: forward             # forward (Float64MultiArray), trajectory (JointTrajectory) or both
      forward_topic: /forward_position_controller/commands
      trajectory_topic: /joint_trajectory_controller/joint_trajectory
      forward_joints: []           # the forward controller's joint order; empty: the body's joints in URDF order
      state_timeout: 0.1           # s without a joint state before the watchdog ends the request and holds the last command
      max_acceleration: 500.0      # rad/s², every commanded joint, on top of position and velocity limits (the shipped signs exceed it in ~1% of ticks on GR1T2 and G1)
      trajectory_lead: 0.05        # s: time_from_start of each trajectory's one point
      use_policies: false          # true: signs with a policy for this body play through it on the robot too (measure your robot first: README, "A robot under the loop")
    # Learning a sign (`signbot train`); not node parameters, kept here so policies learn on
    # the physics and reward above. PPO names and meanings are stable-baselines3's.
    train:
      total_timesteps: 2000000     # environment samples at most (warm-up rollout + whole updates)
      n_envs: 2                    # worker threads, one environment each
      seed: 0
      eval_every: 5                # score the deterministic policy (2000 physics steps) every N updates; the best is kept
      env:
        policy_hz: 30.0            # actions per second; each is held for 240/30 = 8 physics steps
        action_mode: residual      # residual: PD target = reference + action_scale × action; absolute: the paper's
        action_scale: 0.05         # rad per unit action (residual mode)
        episode_steps: 2000        # physics steps per training episode
        termination_reward: 0.3    # a per-step reward below this ends the episode early
        base: {targets: interpolated, target_velocity: reference, servo_lead: true, inverse_dynamics: true}   # the targets a residual action is added to (as `retarget`)
      ppo:
        learning_rate: 0.0001
        n_steps: 2048              # per environment per rollout
        batch_size: 512
        n_epochs: 5
        gamma: 0.95
        gae_lambda: 0.95
        clip_range: 0.2
        ent_coef: 0.0
        vf_coef: 0.5
        max_grad_norm: 0.5
        target_kl: 0.02            # stop an update's epochs past 1.5 × this
        net_arch: {pi: [128, 128], vf: [128, 128]}
        log_std_init: -1.0
        ortho_init: true
        action_head_gain: 0.0      # 0: the untrained policy is exactly ideal retargeting (SB3 uses 0.01)
      # A robot's body (its description has a `servo`: urdf/robots/*.body.yaml) trains with a
      # history and a different robot each episode; signbot's own body learns its one plant.
      robots:
        history: 3                 # past policy periods observed: tracking errors and actions
        action_scale: 0.1          # rad per unit action: a robot's servo lags more than signbot's PD
        randomise:
          gains: 3.0               # kp and kd each log-uniform in [1/3, 3] x the description's, per class
          unpublished_gains: 4.0   # the same for classes marked `published: false` (hands)
          armature: 2.0            # log-uniform factor in [1/2, 2], per class
          friction: 2.0            # Coulomb and viscous friction x uniform [0, 2], per class
          mass: 0.15               # each moving link's mass and inertia x uniform [0.85, 1.15]
          com_m: 0.01              # each moving link's centre of mass shifted up to 1 cm per axis
          command_latency_s: [0.0, 0.03]   # uniform, replaces the description's
          state_latency_s: [0.0, 0.03]
          kinematic: 0.5           # share of episodes on a robot that follows its commands exactly,
          kinematic_lag_s: [0.0, 0.03]   #   through a first-order lag of this time constant
          position_noise: 0.002    # rad, standard deviation, on observed joint positions
          velocity_noise: 0.05     # rad/s, on observed joint velocities
