frame_id: map
default_family: tag36h11
default_size: 0.20
tags:
  - id: 0
    position: [3.0, 0.6, 1.0]
    orientation: [0.5, -0.5, -0.5, 0.5]
  - id: 1
    family: tag 36h11
    position: [3.0, 0.1, 1.0]
    orientation: [0.5, -0.5, -0.5, 0.5]
  - id: 2
    position: [3.0, -0.4, 1.0]
    orientation: [0.5, -0.5, -0.5, 0.5]
  - id: 3
    position: [3.0, -0.9, 1.0]
    orientation: [0.5, -0.5, -0.5, 0.5]
