# The authors' environment (tfederico/MimicTest, PyBullet) as far as signbot's body can express
# it, for comparing scores with the paper's: `signbot --config config/paper.yaml evaluate ...`.
# Only what differs from config/signbot.yaml is here. What stays different: signbot's root is
# fixed (theirs is free: the body settles and drifts, a constant ~1.9 cm root and ankle offset),
# and signbot's looping clips blend the last frame into the first.
signbot:
  ros__parameters:
    reward:
      timing: before_step          # their reward is computed before the action is applied
      # Their end effectors: both ankles, the right wrist and (surely meant to be the left
      # wrist) the left thumb's proximal link, whose origin is the thumb's base.
      end_effectors: [right_foot_link, left_foot_link, right_hand_link, left_thumb_metacarpal_link]
      end_effector_point: center_of_mass   # PyBullet's getLinkState position, which their reward reads
    retarget:
      targets: next_keyframe       # their harness feeds Frames[frameNext] ...
      target_velocity: zero        # ... with target velocity 0
    # Training under the profile: residual actions on the same targets, so an untrained
    # policy is exactly this profile's retargeting.
    train:
      env:
        base: {targets: next_keyframe, target_velocity: zero}
