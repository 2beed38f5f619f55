frame_id: map
default_family: tag36h11
default_size: 0.20
tags: {id: 1, position: [0, 0, 0], orientation: [0, 0, 0, 1]}
