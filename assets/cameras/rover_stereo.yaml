# The rectified cameras of robots/rover.yaml's stereo rig (paper 003: 4.0 mm lenses; on a 1/3" sensor at 640x480,
# 7.5 um pixels: fx = fy = 533.3 px, 62 deg horizontal field of view). A real rig's `vantage calibrate` file can
# stand in its place (it also gives the baseline).
image_width: 640
image_height: 480
camera_name: rover_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [533.3, 0.0, 319.5, 0.0, 533.3, 239.5, 0.0, 0.0, 1.0]
