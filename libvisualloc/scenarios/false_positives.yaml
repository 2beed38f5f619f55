# false_positives: warehouse_loop with spurious decodes of ids that are not
# in the map, and one tag (id 3, on the south wall) hanging 1 m away from
# where the map puts it.
extends: warehouse_loop
description: spurious decodes of unmapped ids, and one tag moved 1 m since mapping
events:
  false_positives:
    rate_per_frame: 0.05    # probability of a spurious decode in a camera frame
    id_min: 500             # ids drawn from [id_min, id_max], none in the map
    id_max: 586
    size_px_min: 18         # edge of the spurious quad, px
    size_px_max: 45
  moved_tag:
    id: 3
    shift: [1.0, 0.0, 0.0]  # m in the tag's own frame (x along the wall)
