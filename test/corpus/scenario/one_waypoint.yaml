extends: warehouse_loop
route:
  waypoints: [[2, 2]]
