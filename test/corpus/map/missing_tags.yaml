frame_id: map
default_family: tag36h11
default_size: 0.20
