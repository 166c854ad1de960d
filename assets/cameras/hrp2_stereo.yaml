# The rectified cameras of robots/hrp2.yaml's stereo head (320x240, fx = fy = 540 px), for renders of what the head
# sees (e.g. examples/simulated_robot_driver.py). near/far = the stereo range.
image_width: 320
image_height: 240
camera_name: hrp2_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [540.0, 0.0, 159.5, 0.0, 540.0, 119.5, 0.0, 0.0, 1.0]
vantage:
  near: 0.3
  far: 3.5
