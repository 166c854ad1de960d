# A wide 320x240 camera with barrel distortion, as ROS 2 prints its sensor_msgs/msg/CameraInfo
# (`ros2 topic echo --once /camera_info`). The vantage block asks for the raw, distorted image, which the
# ray-casting backends (reference, embree, egl-compute) render through the lens; without it Vantage renders the
# rectified image of its projection matrix p.
header:
  stamp:
    sec: 0
    nanosec: 0
  frame_id: wide_camera
height: 240
width: 320
distortion_model: plumb_bob
d: [-0.3, 0.1, 0.002, -0.001, 0.0]
k: [200.0, 0.0, 160.8, 0.0, 200.0, 119.2, 0.0, 0.0, 1.0]
r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
p: [150.0, 0.0, 159.5, 0.0, 0.0, 150.0, 119.5, 0.0, 0.0, 0.0, 1.0, 0.0]
binning_x: 0
binning_y: 0
roi: {x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false}
vantage: {image: raw, near: 0.05, far: 20.0, min_range: 0.3, max_range: 6.0}
