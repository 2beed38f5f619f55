# sparse_survey: a survey drive over sparse's building and tags (tags only
# at the ends: 12 of them), driven as warehouse_survey drives
# warehouse_loop's: 0.5 m/s, each lap round the racks both ways.
extends: sparse
description: survey drive of the sparse map, 0.5 m/s, each lap round the racks both ways
route:
  waypoints: [[4, 3.5], [36, 3.5], [36, 16.5], [4, 16.5], [4, 3.5], [4, 16.5], [36, 16.5], [36, 3.5]]
  closed: true            # ... back to [4, 3.5]: one lap, both directions
  laps: 2                 # 9.0 mm / 0.17 deg max with 3 anchors (README "Surveying the map")
  max_speed: 0.5          # m/s
  corner_speed: 0.4       # m/s
