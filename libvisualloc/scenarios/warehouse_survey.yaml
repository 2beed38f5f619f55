# warehouse_survey: a survey drive over warehouse_loop's building and tags
# (`visualloc survey`, README "Surveying the map": slowly near the tags,
# both directions of every aisle, the loops several times). Each lap goes
# round the racks one way, turns on the spot and goes round the other way.
extends: warehouse_loop
description: survey drive, 0.5 m/s, each lap round the racks both ways
route:
  waypoints: [[4, 3.5], [36, 3.5], [36, 16.5], [4, 16.5], [4, 3.5], [4, 16.5], [36, 16.5], [36, 3.5]]
  closed: true            # ... back to [4, 3.5]: one lap, both directions
  laps: 4                 # 9.1 mm / 0.12 deg max with 3 anchors (README "Surveying the map")
  max_speed: 0.5          # m/s
  corner_speed: 0.4       # m/s
