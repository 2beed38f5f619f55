# kidnapped: warehouse_loop, but 100 s into the run the robot is carried
# 5 m ahead along its route; odometry sees nothing of it. initial_pose.csv
# holds the true start pose.
extends: warehouse_loop
description: the robot is carried 5 m away mid-run, unseen by odometry
events:
  kidnap:
    at: 100.0        # s after the start
    distance: 5.0    # m, straight line from where it was taken
