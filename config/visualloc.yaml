# visualloc_node parameters (private: ~name). Every key the node reads is
# here with its default; an unknown or misspelled key, a wrong type or a value
# out of range stops the node at start-up with a message naming the key.
# Loaded by launch/visualloc.launch (used by robot.launch and demo.launch);
# map_file and rig_file come from the launch arguments.
# The same file drives the bench: `visualloc localize DIR --config
# config/visualloc.yaml` reads the localizer's keys (fusion, detector,
# guided_detection, measurement, ekf, seed and the odometry / image rules
# below) strictly (file, line and key of any error) and runs the very online
# loop the node runs (libvisualloc localizer/online_localizer.h); the node's
# own keys (frames, topics, rates, files) are accepted there and not used.

# --- files -------------------------------------------------------------------
# map_file: map.yaml (doc/formats.md): where the tags hang. Required.
# rig_file: rig.yaml: the cameras, intrinsics and T_base_camera. Required.
# cameras: the rig cameras to use, by name; [] = all of them. Each camera
#   <name> is read from <name>/image_raw (image_transport; remap as needed).
cameras: []
# use_camera_info: take each camera's intrinsics from <name>/camera_info
#   (sensor_msgs/CameraInfo, plumb_bob or equidistant) instead of the rig file;
#   the localizer starts when every camera has sent one. Extrinsics always come
#   from the rig file.
use_camera_info: false
# wait_for_files_s: wait up to this long [s] for map_file and rig_file to
#   appear (demo.launch: the simulator writes them at start-up); 0 = a missing
#   file stops the node at once.
wait_for_files_s: 0.0

# --- frames (REP-105) ----------------------------------------------------------
map_frame: map
odom_frame: odom
# base_frame: the robot frame; "" = the rig file's base_frame.
base_frame: ""
# publish_tf: publish map -> odom (the localization). Off when another node
#   (e.g. robot_localization fusing ~pose) owns map -> odom.
publish_tf: true
# publish_camera_tf: publish static base_frame -> <camera>_optical_frame from
#   the rig. Off when the robot's URDF (robot_state_publisher) already does.
publish_camera_tf: true

# --- odometry ------------------------------------------------------------------
# odom_source: "topic" (nav_msgs/Odometry on `odom`, its pose = T_odom_base)
#   or "tf" (odom_frame -> base_frame polled from tf).
odom_source: topic
# odom_tf_poll_hz: odom_source tf: how often tf is polled [Hz].
odom_tf_poll_hz: 50.0
# odom_timeout_s: no odometry for longer than this [s, ROS time] is stale
#   odometry: an ERROR in diagnostics; map -> odom is then no longer published
#   (tf lookups of map -> base_link fail after transform_tolerance_s) and
#   ~pose / ~odometry carry the last estimate, stamped now, with a covariance
#   that grows (stale_odom_*); everything resumes with the odometry.
odom_timeout_s: 0.5
# stale_odom_speed_mps, stale_odom_yaw_rate_rad_s: while odometry is stale the
#   robot may still move: the published 1-sigma grows by this much per second
#   since the last odometry [m/s, rad/s] (the robot's top speed and turn rate).
stale_odom_speed_mps: 1.5
stale_odom_yaw_rate_rad_s: 1.0
# odom_wait_s: an image stamped after the newest odometry waits up to this
#   long [s, wall] for odometry to catch up before it is fused.
odom_wait_s: 0.1
# max_image_ahead_s: an image still stamped more than this [s] after the
#   newest odometry is not fused (the motion since is unknown; fusing it as if
#   the robot stood still would drag the pose), counted in diagnostics
#   (images_not_fused).
max_image_ahead_s: 0.1
# time_jump_reset_s: ROS time or odometry stamps going back by more than this
#   [s] (a bag loop, a simulator restart) reset the localizer, which then
#   re-initializes from the tags. Smaller steps back: the sample is dropped.
time_jump_reset_s: 1.0
odom_queue_size: 50

# --- outputs -------------------------------------------------------------------
# output_delay_s: ~odometry, ~pose and map -> odom carry the estimate of the
#   odometry sample this long [s] before the newest (stamped with its stamp),
#   with every image stamped up to it that arrived by then: the same estimates
#   whatever the images' latency up to this (detection included), and the
#   same as `visualloc localize --config` gives on a recording of the drive
#   (test/node_vs_cli). A later image is still fused, counted in the status
#   (images_after_output). 0 = the newest sample's estimate at once (it then
#   lacks the images still in flight). Must be < ekf/history_s.
output_delay_s: 0.1
# tf_rate_hz: map -> odom is republished at this rate [Hz] ...
tf_rate_hz: 30.0
# transform_tolerance_s: ... stamped this far in the future [s] (as amcl's
#   transform_tolerance), so that map -> base_link can be looked up at the
#   newest odometry stamp.
transform_tolerance_s: 0.1
# max_position_sigma_m: a 1-sigma position uncertainty above this [m] is a
#   WARN in diagnostics.
max_position_sigma_m: 0.5
# nominal_sigma_m, nominal_sigma_rad: fusion seed and odometry estimate no
#   covariance; ~pose and ~odometry then carry this nominal 1-sigma one
#   (never a zero covariance) [m, rad].
nominal_sigma_m: 0.1
nominal_sigma_rad: 0.05
debug_image:
  # axis_fraction: length of the tag axes drawn in ~debug_image/<camera>, as a
  #   fraction of the tag size.
  axis_fraction: 0.5

# --- cameras -------------------------------------------------------------------
# camera_timeout_s: a camera silent for longer than this [s] is a WARN
#   ("camera stopped") in diagnostics; the others go on.
camera_timeout_s: 1.0
# image_queue_size: ROS subscriber queue per camera. Each camera's worker
#   keeps only the newest image besides the one it processes; older images are
#   dropped and counted (diagnostics: images_dropped), never queued.
image_queue_size: 1
# max_image_rate_hz: per camera, images stamped less than 1/max_image_rate_hz
#   after the previous one used are dropped and counted (diagnostics:
#   images_dropped_rate), as are repeated stamps: a flooding or re-sending
#   driver cannot load the node. Images stamped before the previous one (out
#   of order) are used (the filter applies them at their stamps, up to
#   ekf/history_s late) and counted (images_out_of_order). 0 = no limit.
max_image_rate_hz: 60.0

# --- sightings log (service ~log_sightings, std_srvs/SetBool) -------------------
# sightings_file: where to log every tag seen, in the sightings.csv format that
#   `visualloc calibrate` reads; relative paths are relative to the node's
#   working directory (ROS_HOME, ~/.ros). An existing file is never
#   overwritten: the log goes to <stem>_<n>.csv instead (the service says which).
sightings_file: sightings.csv
# log_sightings: start logging at start-up.
log_sightings: false
# sightings_flush_s: how often the log is written out [s].
sightings_flush_s: 1.0

# --- fusion ----------------------------------------------------------------------
# fusion: "ekf" (default: EKF on (x, y, yaw) driven by odometry, Mahalanobis
#   gate, delayed measurements, relocalization), "seed" (the 2015 thesis
#   algorithm, for comparison), "odometry" (dead reckoning from the first fix).
fusion: ekf
# max_correction_speed_mps, max_correction_rate_rad_s (ekf): a correction (tags
#   seen again after a long stretch) is spread out at no more than this speed
#   instead of making the published pose jump; the part not yet applied is
#   added to the published covariance. Relocalization and initialpose apply at
#   once. <= 0: publish the filter state as it is.
max_correction_speed_mps: 0.5
max_correction_rate_rad_s: 0.1
# first_fix_max_sigma_m (ekf): a fix from tags (the first, and after each
#   relocalization) and a rough initialpose (ekf/init_sigma_m) are published
#   only once the filter's position sigma sqrt(var x + var y) is at most this
#   [m]: a lone far tag gives a fix tens of cm off with a sigma to match.
#   Until then no pose and no map->odom are published. <= 0: publish at once.
first_fix_max_sigma_m: 0.05

detector:
  # families: AprilTag families to detect (tag36h11 tag25h9 tag16h5 tagStandard41h12).
  families: [tag36h11]
  # decimate: libapriltag quad_decimate (>= 1). 2 halves the resolution of the
  #   quad search (about 3x faster); corners are still refined at full resolution.
  decimate: 1.0
  # blur_sigma: quad_sigma [px]; negative sharpens.
  blur_sigma: 0.0
  # threads: libapriltag worker threads per camera (1..64).
  threads: 1
  refine_edges: true
  # sharpening: decode_sharpening (>= 0).
  sharpening: 0.25
  # min_decision_margin: weaker decodes are dropped (>= 0).
  min_decision_margin: 0.0
  # max_hamming: decodes with more corrected bits are dropped (0..2).
  max_hamming: 1

guided_detection:
  # The detector searches, at full resolution, only where the mapped tags
  # should appear by the filter's pose at the image stamp and its covariance
  # (detection/guided_detector.h), and the whole frame periodically and
  # whenever lost, uncertain, or the expected tags were not found (unmapped
  # ids, moved tags, a wrong pose). enabled: false = whole frames at
  # detector/decimate (the localizer's detection "full").
  enabled: true
  full_frame_period_s: 1.0   # each camera's whole frame at least this often [s]
  margin_fraction: 0.5       # search margin around a predicted tag, fraction of its size...
  min_margin_px: 24.0        # ...at least this [px]...
  position_margin_m: 0.15    # ...and this much pose error / motion at the tag's depth [m]...
  n_sigma: 3.0               # ...plus this many sigmas of the pose's position and heading
  sweep_period_s: 0.0        # > 0: a decimate-2 whole-frame pass this often finds unpredicted tags [s]
  max_sigma_m: 0.3           # a pose less certain than this (1 sigma) searches whole frames [m]
  retry_full_frame_s: 0.25   # expected tags not found: whole frame, at most this often [s]
  min_tag_px: 12.0           # tags projecting smaller cannot be decoded: not searched [px]
  # (tags beyond measurement/max_range_m are not searched either)

measurement:  # the joint robot pose from all tags of one image (pose/joint_pose.h)
  pixel_sigma_px: 0.3        # corner noise, 1 sigma [px] (libapriltag at 640x480: 0.2-0.3)
  max_height_error_m: 0.25   # tag centre height vs the map (+5 % of range): implausible above [m]
  consensus_tol_m: 0.2       # a tag agrees with a robot-pose hypothesis within this [m] ...
  consensus_tol_per_m: 0.05  # ... plus this per metre of range
  max_tag_rms_px: 3.0        # a tag whose reprojection RMS exceeds this is rejected [px]
  ambiguity_chi2: 9.0        # lone tag: IPPE fits within this chi^2 of the best are indistinguishable
  max_range_m: 15.0          # tags farther from the camera are not used [m]

ekf:  # fusion: ekf (fusion/ekf_filter.h); defaults: a warehouse AGV's wheel odometry
  # Odometry noise, a random walk (core/odometry_noise.h, the model the
  # simulator and `visualloc calibrate` use too): an increment that drives d m
  # and turns theta rad has var(distance) = a_tt^2 d + a_tr^2 theta and
  # var(heading) = a_rr^2 theta + a_rt^2 d. a_rt is the heading error that
  # grows while driving straight (wheel slip, floor joints); leave none at 0.
  # `visualloc calibrate` estimates the terms from a drive (odometry noise
  # estimate): use its figures here, rounded up.
  a_tt: 0.01                 # a1: distance noise, m per sqrt(m travelled) (1 sigma)
  a_tr: 0.002                # a2: distance noise, m per sqrt(rad turned)
  a_rr: 0.0055               # a3: heading noise, rad per sqrt(rad turned)
  a_rt: 0.0009               # a4: heading noise, rad per sqrt(m travelled)
  floor_trans_m_per_sqrt_s: 0.0005  # process noise while standing still
  floor_rot_rad_per_sqrt_s: 0.0001
  gate_chi2: 16.27           # Mahalanobis gate, 3 dof (99.9 %)
  lone_tag_max_sigma_m: 0.25 # a lone tag is used only once the position is this certain (1 sigma) [m]
  lone_tags_while_unsure: true  # before that, a lone tag whose planar flip is ruled out (fisheye rigs, sparse tags)
  doubt_s: 0.5               # robot time after a gated measurement during which whole frames are searched [s]
  reloc_count: 3             # consecutive agreeing gated-out multi-tag measurements that relocalize
  reloc_radius_m: 0.3
  reloc_angle_rad: 0.1
  history_s: 3.0             # how late an image may arrive and still be fused [s]
  init_sigma_m: 1.0          # covariance of an initialpose that carries none (m, rad)
  init_sigma_rad: 0.35
  estimate_odometry_errors: true  # wheel scale, turn scale and yaw drift as filter states
  scale_sigma: 0.02          # their prior 1 sigma: distance scale error
  turn_sigma: 0.03           # turn scale error
  drift_sigma: 0.003         # yaw drift [rad per m] (0.17 deg/m)
  odom_error_walk: 0.0001    # random walk of each, per sqrt(m) or sqrt(rad)

seed:  # fusion: seed (fusion/seed_fusion.h; the thesis's tuning)
  range_near_m: 1.0          # camera-to-tag distance ranges [0, near), [near, mid), >= mid
  range_mid_m: 2.0
  w_near: 3.0                # their weights
  w_mid: 2.0
  w_far: 1.0
  disk_radius_m: 3.0         # per-tag estimates farther than this from the previous one are dropped
  disk_angle_rad: 0.5235987755982988   # ... or turned more than this (30 deg)
  odom_weight: 1.5           # weight of the odometry prediction (0 after a near tag)

# diagnostic_period: diagnostic_updater's publication period [s] (its own key).
diagnostic_period: 1.0
