frame_id: map
default_family: tag36h11
default_size: 0.20
tags:
  - id: 0
    position: [3.0, 0.6