base_frame: base_link
cameras:
  - name: left
    image_width: 640
    image_height: 480
    camera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]
    distortion_model: plumb_bob
    distortion_coefficients: [0, 0, 0, 0, 0]
    position: [0.3, 0.1, 0.5]
    orientation: [-0.5, 0.5, -0.5, 0.5]
  - name: right
    image_width: 640
    image_height: 480
    camera_matrix: [0, 0, 320, 0, 500, 240, 0, 0, 1]
    distortion_model: plumb_bob
    distortion_coefficients: [0, 0, 0, 0, 0]
    position: [0.3, -0.1, 0.5]
    orientation: [-0.5, 0.5, -0.5, 0.5]
