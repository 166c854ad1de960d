# HRP-2 stereo head, simulated (paper 000). Angles in degrees only in keys ending in _deg; lengths in metres.
name: hrp2
stereo:
  image_width: 320          # the real head grabs 640x480; half resolution keeps the simulation cheap
  image_height: 240
  fx: 540.0                 # 33 deg horizontal field of view: fx = 160 / tan(16.5 deg)
  fy: 540.0
  cx: 159.5
  cy: 119.5
  baseline: 0.144           # left to right optical centre
  min_depth: 0.3            # stereo matching range (camera z)
  max_depth: 3.5
  disparity_noise_px: 0.3   # sigma_d of the disparity (truth_depth simulation)
  matching: {num_disparities: 272}   # f*b/272 = 0.29 m: the matcher reaches min_depth
head:
  pan_limits_deg: [-45, 45]
  tilt_limits_deg: [-30, 45]       # positive tilt looks down
  waist_limits_deg: [-180, 180]    # waist = torso yaw in the world; the legs step it round in place
  camera_heights: [1.4, 1.1]       # first: the camera height when walking; then a crouched height
body:
  radius: 0.25                     # footprint for the navigation map
  height: 1.45
recognition:
  min_range: 0.6                   # [R_min, R_max]: distances at which the target can be recognised
  max_range: 2.6
