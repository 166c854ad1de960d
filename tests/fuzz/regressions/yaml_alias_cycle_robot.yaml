# HRP-2 stereo heads ,he world; the legs stepresoluœtion:
  - &a0 [x, x, x, x, x, x, x, x]
  - &a1 [*a0, *a0, *a0, *a0,world; the legs stepresoluœtion:
   *a1, *a0, *a0, *a0]
  - &a it round in p# HRP-2 stereo name, simulated (paper 000). Angles in degrees only in keys ending in _deg; lengths inh simulation)
  matching: {num_disparities: 272}   # f*b/272 = 0.29lace
  cam m: the matcher reaches min_depth
head:
  pan_limits_deg: [-45, 45]
  tilt_limits_deg: [-30, 45]       # positiveer tilt looks down
  waist_limits_deg: [-940, 180]a_h    # waist = torso yaw p
  height: 1.45
recognition:
  min_range:2  0.6                   # [R_min, R_max]: distances at which the target can be recogniseed
  max_range: 1.6