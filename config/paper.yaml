# The authors' environment (tfederico/MimicTest, PyBullet) as far as signbot's body can express
# it, for comparing scores with the paper's: `signbot --config config/paper.yaml evaluate ...`.
# Only what differs from config/signbot.yaml is here. What stays different: signbot's root is
# fixed (theirs is free and settles 1.85 cm below the reference: `root_offset` mounts signbot's
# body there instead), and their body is their URDF, not signbot's.
signbot:
  ros__parameters:
    sim:
      pd: stable_pd                # PyBullet's STABLE_PD_CONTROL: only the damping is implicit
      root_offset: [0.0, 0.0, -0.0185]   # their free root's mean offset from the reference
    reward:
      timing: before_step          # their reward is computed before the action is applied
      # Their end effectors: both ankles, the right wrist and (surely meant to be the left
      # wrist) the left thumb's proximal link, whose origin is the thumb's base.
      end_effectors: [right_foot_link, left_foot_link, right_hand_link, left_thumb_metacarpal_link]
      end_effector_point: center_of_mass   # PyBullet's getLinkState position, which their reward reads
      # Their kinematic reference model sleeps after the first step, so the velocities their
      # reward reads of it are 0.
      reference_velocity: zero
      seam: restart                # DeepMimic's loop: the last frame jumps back to the first
    retarget:
      targets: next_keyframe       # their harness feeds Frames[frameNext] ...
      target_velocity: zero        # ... with target velocity 0
    # Training under the profile: residual actions on the same targets, so an untrained
    # policy is exactly this profile's retargeting.
    train:
      env:
        base: {targets: next_keyframe, target_velocity: zero}
