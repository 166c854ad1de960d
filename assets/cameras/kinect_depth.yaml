# A Kinect-class depth camera (640x480, fx = fy = 525 px: 62 deg horizontal, 49 deg vertical field of view), ideal
# pinhole; the robot file sets its range (paper 003's rover: 2.5 m).
image_width: 640
image_height: 480
camera_name: kinect_depth
camera_matrix:
  rows: 3
  cols: 3
  data: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]
vantage:
  near: 0.5
  far: 4.0
