# sparse: the warehouse_loop route with tags only near the ends of the
# building, so that the long aisles (about 20 m) have none in view.
extends: warehouse_loop
description: tags only at the ends of the building; long stretches without any
world:
  tags:
    walls:
      - {wall: east, side: left, start: 3, spacing: 4.5, heights: [1.3, 1.8]}
      - {wall: west, side: left, start: 3, spacing: 4.5, heights: [1.3, 1.8]}
      - {wall: rack_west, side: left, start: 1.5, spacing: 3, heights: [1.4]}
      - {wall: rack_east, side: left, start: 1.5, spacing: 3, heights: [1.4]}
    columns: []
