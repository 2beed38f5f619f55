# bad_start: warehouse_loop (two laps) with an initial pose 3 m and 40 deg
# away from the truth in initial_pose.csv.
extends: warehouse_loop
description: the operator's initial pose is wrong by 3 m and 40 deg
route:
  laps: 2
initial_pose:
  write: true
  error_xy: [2.4, -1.8]   # 3.0 m
  error_yaw_deg: 40
