base_frame: base_link
cameras: []
