# warehouse_loop: several laps of a closed route around a central rack block
# in a 40 m x 20 m warehouse, like the thesis's test site. Every key of a
# scenario appears here with its unit; the other built-in scenarios extend
# this one (`extends: warehouse_loop`) and override a few keys: mappings
# merge key by key, lists replace. Unknown keys are errors.
# Frames: map (x east, y north, z up, floor at z = 0), metres, degrees where
# the key says _deg.
description: three laps around the central racks, tags on walls and columns

world:
  # Walls: vertical planes over segments; a wall's "left" face is on the
  # left when walking from `from` to `to`.
  walls:
    - {name: south, from: [0, 0], to: [40, 0]}      # outer walls, counter-clockwise: left = inside
    - {name: east, from: [40, 0], to: [40, 20]}
    - {name: north, from: [40, 20], to: [0, 20]}
    - {name: west, from: [0, 20], to: [0, 0]}
    - {name: rack_south, from: [32, 7], to: [8, 7]}   # the central rack block, clockwise: left = outside
    - {name: rack_west, from: [8, 7], to: [8, 13]}
    - {name: rack_north, from: [8, 13], to: [32, 13]}
    - {name: rack_east, from: [32, 13], to: [32, 7]}
  # Columns: boxes of full height (centre, size in x and y).
  columns:
    - {name: c_s1, center: [10, 1.2], size: [0.4, 0.4]}
    - {name: c_s2, center: [20, 1.2], size: [0.4, 0.4]}
    - {name: c_s3, center: [30, 1.2], size: [0.4, 0.4]}
    - {name: c_n1, center: [10, 18.8], size: [0.4, 0.4]}
    - {name: c_n2, center: [20, 18.8], size: [0.4, 0.4]}
    - {name: c_n3, center: [30, 18.8], size: [0.4, 0.4]}
  # Tag placement rules. Ids are given in order, from first_id: the wall
  # rows first (in this order), then the column rules.
  tags:
    family: tag36h11
    size: 0.20            # black border edge, m
    first_id: 0
    standoff: 0.005       # the tag face stands this far off its surface, m
    walls:                # rows along wall faces: start, start+spacing, ... up to end (default: the wall's end)
      - {wall: south, side: left, start: 2, spacing: 4, heights: [1.2, 1.7]}
      - {wall: north, side: left, start: 2, spacing: 4, heights: [1.2, 1.7]}
      - {wall: east, side: left, start: 3, spacing: 5, heights: [1.3, 1.8]}
      - {wall: west, side: left, start: 3, spacing: 5, heights: [1.3, 1.8]}
      - {wall: rack_south, side: left, start: 2, spacing: 4, heights: [1.5, 1.1]}
      - {wall: rack_north, side: left, start: 2, spacing: 4, heights: [1.5, 1.1]}
      - {wall: rack_west, side: left, start: 1.5, spacing: 3, heights: [1.4]}
      - {wall: rack_east, side: left, start: 1.5, spacing: 3, heights: [1.4]}
    columns:              # on each listed face of each column, one tag per height (two = a pair)
      - {columns: [c_s1, c_s2, c_s3], faces: [+y], heights: [1.1, 1.6]}
      - {columns: [c_n1, c_n2, c_n3], faces: [-y], heights: [1.1, 1.6]}

route:
  waypoints: [[4, 3.5], [36, 3.5], [36, 16.5], [4, 16.5]]
  closed: true            # each lap returns to the first waypoint
  laps: 3
  max_speed: 1.2          # m/s, at most 1.5
  corner_speed: 0.8       # m/s on corner arcs
  max_yaw_rate_deg: 45    # deg/s, at most 45
  max_accel: 0.5          # m/s^2
  max_yaw_accel_deg: 90   # deg/s^2 (turns on the spot)
  corner_radius: 1.5      # m, corners are rounded with arcs
  spin_above_deg: 120     # sharper turns are made on the spot
  start_dwell: 2.0        # s at rest before moving
  end_dwell: 1.0          # s at rest at the end

robot:
  base_frame: base_link   # x forward, y left, z up, at the floor
  cameras:                # two cameras at the front, angled outwards (the thesis's rig)
    - name: left
      image_size: [640, 480]
      model: plumb_bob                  # pinhole | plumb_bob | equidistant (fisheye, hfov up to 180)
      hfov_deg: 60                      # fx = fy = (width/2) / tan(hfov/2); equidistant: (width/2) / (hfov/2 rad)
      principal_offset: [1.3, -0.8]     # px from the image centre ((w-1)/2, (h-1)/2)
      distortion: [-0.06, 0.012, 0.0004, -0.0003, 0.0]   # plumb_bob k1 k2 p1 p2 k3 (equidistant k1..k4)
      position: [0.35, 0.15, 0.50]      # m in base_link
      yaw_deg: 30                       # turned left of forward
      pitch_deg: 15                     # looking up (tags hang above the cameras)
    - name: right
      image_size: [640, 480]
      hfov_deg: 60
      principal_offset: [-0.9, 1.1]
      distortion: [-0.05, 0.010, -0.0002, 0.0005, 0.0]
      position: [0.35, -0.15, 0.50]
      yaw_deg: -30
      pitch_deg: 15

rates:
  odometry_hz: 50
  groundtruth_hz: 50
  camera_hz: 15           # each camera; they are not synchronized:
  camera_phase_ms:        # camera c's frames are at phase + k / camera_hz
    - {camera: left, phase_ms: 0}
    - {camera: right, phase_ms: 31}

noise:
  pixel_noise_px: 0.25    # std of each corner coordinate in sightings.csv
  odometry:               # per step of ds m and dyaw rad (sim/odometry_simulator.h)
    scale_error: 0.012                # ds_odo = ds (1 + scale_error) + ...
    turn_scale_error: 0.015           # dyaw_odo = dyaw (1 + turn_scale_error) + ...
    yaw_drift_deg_per_m: 0.03         # ... + yaw_drift |ds|
    distance_noise_m_per_sqrt_m: 0.01 # random walk: std grows with sqrt(distance)
    yaw_noise_deg_per_sqrt_m: 0.05
    yaw_noise_deg_per_sqrt_rad: 0.3

visibility:               # what a camera sees (sightings and images alike)
  max_range: 9.0          # m, camera to tag centre
  max_view_angle_deg: 72  # tag normal vs the ray to the camera
  min_edge_px: 14         # shortest projected edge of the black square (libapriltag finds half
                          # of the rendered tags at 12-16 px, 18 % at 8-12 px, 91 % at 16-20 px)
  image_margin_px: 4      # every corner this far inside the image
  occlusion: true         # walls and columns hide tags (2-D ray test)

events: {}                # none here; see false_positives.yaml, kidnapped.yaml

initial_pose:             # initial_pose.csv: T_map_base at the first stamp, as an operator gives it
  write: true
  error_xy: [0, 0]        # m added to the true start position (map frame)
  error_yaw_deg: 0

rendering:                # --images
  sensor_noise_grey: 2.5  # std of additive noise, grey levels
  exposure_ms: 8          # motion blur: the image moves during the exposure
  lighting_variation: 0.25
  occlusion_probability: 0.03   # per drawn tag: a bar covers part of it
  supersampling: 8        # n x n samples in edge pixels (edge position error <= 1/16 px)
