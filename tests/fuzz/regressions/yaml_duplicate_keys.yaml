image_width: 640
image_width: 320
image_height: 480
