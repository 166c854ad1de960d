# The rectified cameras of robots/pr2.yaml's narrow stereo pair (640x480, fx = fy = 772.5 px: 45 deg horizontal).
image_width: 640
image_height: 480
camera_name: pr2_narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [772.5, 0.0, 319.5, 0.0, 772.5, 239.5, 0.0, 0.0, 1.0]
