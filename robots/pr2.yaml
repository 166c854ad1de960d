# A PR2-like head (paper 004): pan/tilt head on a torso lift, a Kinect-class depth camera and the narrow stereo
# pair. Angles in degrees only in keys ending in _deg; lengths in metres.
name: pr2
stereo:
  camera: ../assets/cameras/pr2_narrow_stereo.yaml   # the rectified cameras (a `vantage calibrate` file also works)
  baseline: 0.09
  min_depth: 0.5
  max_depth: 3.0
  disparity_noise_px: 0.3
  matching: {num_disparities: 160, block_size: 5, mode: three_way}
head:
  pan_limits_deg: [-168, 168]
  tilt_limits_deg: [-30, 60]       # positive tilt looks down
  waist_limits_deg: [-180, 180]    # the base turns in place
  camera_heights: [1.35, 1.65]     # torso down, torso up (0.31 m lift)
body:
  radius: 0.45                     # the 0.67 m square footprint's circumscribed half-diagonal
  height: 1.65
recognition:
  min_range: 0.5
  max_range: 2.0
depth_sensor:
  camera: ../assets/cameras/kinect_depth.yaml
  max_range: 3.5
  offset_in_head: [0.0, -0.12, 0.0]  # above the stereo pair
