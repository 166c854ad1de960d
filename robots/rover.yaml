# Paper 003's exploration rover (a TurtleBot-class unicycle base): a fixed stereo rig with 4.0 mm lenses and a
# 21 cm baseline, and a Kinect whose range the paper fixes at 2.5 m. Angles in degrees only in keys ending in _deg.
name: rover
stereo:
  camera: ../assets/cameras/rover_stereo.yaml   # the rectified cameras (a `vantage calibrate` file also works)
  baseline: 0.21
  min_depth: 0.9            # 128 disparities reach down to f*b/128 = 0.875 m
  max_depth: 6.0
  disparity_noise_px: 0.4   # sigma_d of paper 003
  simulation: rendered_images
  matching: {num_disparities: 128, block_size: 5, mode: three_way}
head:
  pan_limits_deg: [0, 0]           # the rig is fixed to the base: the base turns (waist = base heading)
  tilt_limits_deg: [10, 10]        # looking 10 deg down
  waist_limits_deg: [-180, 180]
  camera_heights: [0.45]
body:
  radius: 0.18
  height: 0.5
recognition:
  min_range: 0.6
  max_range: 6.0
depth_sensor:
  camera: ../assets/cameras/kinect_depth.yaml
  max_range: 2.5
  offset_in_head: [0.0, 0.05, 0.0]  # 5 cm below the rig's centre
