# Vantage's default test camera: 160x120 ideal pinhole, about 59.5° horizontal field of view.
# ROS camera_info layout, so that calibration tools and Vantage read the same file.
image_width: 160
image_height: 120
camera_name: vantage_default
camera_matrix:
  rows: 3
  cols: 3
  data: [140.0, 0.0, 79.5, 0.0, 140.0, 59.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [140.0, 0.0, 79.5, 0.0, 0.0, 140.0, 59.5, 0.0, 0.0, 0.0, 1.0, 0.0]
# Vantage-only settings: clipping depths (m) and the recognition range (Euclidean, m).
vantage:
  near: 0.05
  far: 20.0
  min_range: 0.3
  max_range: 6.0
