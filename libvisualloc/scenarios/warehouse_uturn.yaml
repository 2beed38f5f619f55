# warehouse_uturn: up and down the south aisle, turning on the spot (180 deg)
# at each end; the same building and robot as warehouse_loop.
extends: warehouse_loop
description: back and forth along the south aisle with U-turns on the spot
route:
  waypoints: [[4, 3.5], [36, 3.5]]
  closed: true      # A -> B -> A is one lap; the 180 deg turns are made on the spot
  laps: 3
