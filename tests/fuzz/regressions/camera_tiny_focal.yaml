image_width: 640
image_height: 480
camera_matrix: {rows: 3, cols: 3, data: [1e-30, 0, 320, 0, 1e-30, 240, 0, 0, 1]}
