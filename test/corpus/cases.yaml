# The bad-input corpus (issue 9): every case is a file (or a dataset folder
# overlay) that a user could hand to visualloc by mistake. The test
# libvisualloc/src/io/bad_input_corpus_test.cc copies test/corpus/base/ (a
# small good dataset) to a temporary folder, puts the case in place as the
# file named by `as` (or applies the folder: its files replace the base's,
# the names listed in a REMOVE file are deleted), and then requires:
#   - the core reader of that file (and loadDataset of the folder) throws
#     visualloc::InputError whose message names `names` (default: `as`),
#     the `line` (`any`: some line; 0: none) and `key` (key 'K'), and holds `says`;
#   - `visualloc localize` (and `calibrate` / `evaluate` / `simulate` where they
#     read that file) exits with status 1, prints the same on stderr, writes
#     no output, and neither crashes nor hangs (run in a subprocess with a
#     timeout).
# level: dataset = a rule of the dataset folder, not of the file's own reader;
# level: tool = a rule of `visualloc localize` (only the tool is run).
cases:
  - case: map/empty.yaml
    as: map.yaml
    line: 1
    says: "empty YAML document"
    what: "an empty file"
  - case: map/only_comment.yaml
    as: map.yaml
    line: 1
    says: "empty YAML document"
    what: "nothing but a comment"
  - case: map/truncated_in_list.yaml
    as: map.yaml
    line: any
    says: "malformed YAML"
    what: "cut in the middle of a flow list"
  - case: map/truncated_after_key.yaml
    as: map.yaml
    line: 8
    key: "tags[1].orientation"
    says: "missing key"
    what: "cut after a tag's position: the tag has no orientation"
  - case: map/tab_indent.yaml
    as: map.yaml
    line: any
    says: "malformed YAML"
    what: "a tab in the indentation"
  - case: map/unknown_top_key.yaml
    as: map.yaml
    line: 4
    key: "defualt_size"
    says: "unknown key"
    what: "a misspelt top-level key"
  - case: map/unknown_tag_key.yaml
    as: map.yaml
    line: 11
    key: "tags[1].sise"
    says: "unknown key"
    what: "a misspelt tag key"
  - case: map/duplicate_top_key.yaml
    as: map.yaml
    line: 2
    key: "frame_id"
    says: "duplicate key"
    what: "frame_id given twice"
  - case: map/duplicate_tag_key.yaml
    as: map.yaml
    line: 11
    key: "tags[1].position"
    says: "duplicate key"
    what: "a tag with two positions"
  - case: map/duplicate_tag_id.yaml
    as: map.yaml
    line: 11
    key: "tags[2].id"
    says: "duplicate tag id 1 in family tag36h11 (first at line 8)"
    what: "tag id 1 twice"
  - case: map/duplicate_tag_id_family.yaml
    as: map.yaml
    line: 14
    key: "tags[3].id"
    says: "duplicate tag id 0"
    what: "tag id 0 twice, the second with its family spelt out"
  - case: map/zero_size.yaml
    as: map.yaml
    line: 9
    key: "tags[1].size"
    says: "must be > 0"
    what: "a tag of size 0"
  - case: map/negative_default_size.yaml
    as: map.yaml
    line: 3
    key: "default_size"
    says: "must be > 0"
    what: "a negative default size"
  - case: map/nan_size.yaml
    as: map.yaml
    line: 9
    key: "tags[1].size"
    says: "finite"
    what: "a NaN size"
  - case: map/text_size.yaml
    as: map.yaml
    line: 3
    key: "default_size"
    says: "must be a number"
    what: "a size in words"
  - case: map/zero_quaternion.yaml
    as: map.yaml
    line: 10
    key: "tags[1].orientation"
    says: "unit norm"
    what: "a zero quaternion"
  - case: map/nan_quaternion.yaml
    as: map.yaml
    line: 10
    key: "tags[1].orientation[0]"
    says: "finite"
    what: "a NaN quaternion element"
  - case: map/nonunit_quaternion.yaml
    as: map.yaml
    line: 10
    key: "tags[1].orientation"
    says: "unit norm"
    what: "a quaternion of norm 2"
  - case: map/quaternion_wxyz_5.yaml
    as: map.yaml
    line: 10
    key: "tags[1].orientation"
    says: "list of 4 numbers"
    what: "a quaternion with 5 elements"
  - case: map/position_2d.yaml
    as: map.yaml
    line: 9
    key: "tags[1].position"
    says: "list of 3 numbers"
    what: "a 2-D position"
  - case: map/inf_position.yaml
    as: map.yaml
    line: 9
    key: "tags[1].position[0]"
    says: "finite"
    what: "an infinite coordinate"
  - case: map/huge_position.yaml
    as: map.yaml
    line: 9
    key: "tags[1].position[0]"
    says: "must be a number"
    what: "a coordinate beyond double range"
  - case: map/negative_id.yaml
    as: map.yaml
    line: 8
    key: "tags[1].id"
    says: "tag ids are >= 0"
    what: "a negative id"
  - case: map/float_id.yaml
    as: map.yaml
    line: 8
    key: "tags[1].id"
    says: "integer"
    what: "a fractional id"
  - case: map/huge_id.yaml
    as: map.yaml
    line: 8
    key: "tags[1].id"
    says: "integer"
    what: "an id beyond int range"
  - case: map/missing_tags.yaml
    as: map.yaml
    line: 1
    key: "tags"
    says: "missing key"
    what: "no tags key at all"
  - case: map/tags_mapping.yaml
    as: map.yaml
    line: 4
    key: "tags"
    says: "must be a list"
    what: "tags as a mapping, not a list"
  - case: map/bad_family_name.yaml
    as: map.yaml
    line: 9
    key: "tags[1].family"
    says: "non-empty name"
    what: "a family name with a space"
  - case: map/two_documents.yaml
    as: map.yaml
    line: 17
    says: "exactly one document"
    what: "two YAML documents in one file"
  - case: map/root_is_list.yaml
    as: map.yaml
    line: 1
    says: "must be a mapping"
    what: "a bare list of tags"
  - case: map/unknown_alias.yaml
    as: map.yaml
    line: any
    says: "malformed YAML"
    what: "an alias to an anchor that does not exist"
  - case: map/deep_nesting.yaml
    as: map.yaml
    line: any
    what: "lists nested 20000 deep (a stack overflow in a recursive parser)"
  - case: map/binary_garbage.yaml
    as: map.yaml
    line: any
    what: "binary bytes, NULs included"
  - case: rig/matrix_8.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].camera_matrix"
    says: "list of 9 numbers"
    what: "a camera matrix of 8 elements"
  - case: rig/matrix_nested_3x3.yaml
    as: rig.yaml
    line: 14
    key: "cameras[1].camera_matrix"
    says: "list of 9 numbers"
    what: "a 3x3 nested list"
  - case: rig/matrix_skew.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].camera_matrix[1]"
    says: "must be 0"
    what: "a skew term"
  - case: rig/matrix_last_not_one.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].camera_matrix[8]"
    says: "must be 1"
    what: "K[8] = 0"
  - case: rig/zero_fx.yaml
    as: rig.yaml
    line: 14
    key: "cameras[1].camera_matrix[0]"
    says: "fx must be > 0"
    what: "fx = 0"
  - case: rig/negative_fy.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].camera_matrix[4]"
    says: "fy must be > 0"
    what: "fy < 0"
  - case: rig/nan_fx.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].camera_matrix[0]"
    says: "finite"
    what: "fx NaN"
  - case: rig/unknown_distortion.yaml
    as: rig.yaml
    line: 7
    key: "cameras[0].distortion_model"
    says: "unknown distortion model 'kannala_brandt'"
    what: "a distortion model we do not know"
  - case: rig/distortion_count.yaml
    as: rig.yaml
    line: 16
    key: "cameras[1].distortion_coefficients"
    says: "takes 5 (k1 k2 p1 p2 k3) or 4 coefficients, got 3"
    what: "plumb_bob with 3 coefficients"
  - case: rig/equidistant_5.yaml
    as: rig.yaml
    line: 8
    key: "cameras[0].distortion_coefficients"
    says: "takes 4 coefficients, got 5"
    what: "equidistant with 5 coefficients"
  - case: rig/nan_distortion.yaml
    as: rig.yaml
    line: 8
    key: "cameras[0].distortion_coefficients[1]"
    says: "finite"
    what: "a NaN coefficient"
  - case: rig/duplicate_camera.yaml
    as: rig.yaml
    line: 11
    key: "cameras[1].name"
    says: "duplicate camera name 'left'"
    what: "two cameras called left"
  - case: rig/zero_width.yaml
    as: rig.yaml
    line: 4
    key: "cameras[0].image_width"
    says: "must be > 0 pixels"
    what: "an image 0 pixels wide"
  - case: rig/fractional_height.yaml
    as: rig.yaml
    line: 13
    key: "cameras[1].image_height"
    says: "integer"
    what: "half a pixel"
  - case: rig/huge_width.yaml
    as: rig.yaml
    line: 4
    key: "cameras[0].image_width"
    says: "integer"
    what: "a width beyond int range"
  - case: rig/zero_quaternion.yaml
    as: rig.yaml
    line: 18
    key: "cameras[1].orientation"
    says: "unit norm"
    what: "a zero quaternion"
  - case: rig/nan_quaternion.yaml
    as: rig.yaml
    line: 10
    key: "cameras[0].orientation[3]"
    says: "finite"
    what: "a NaN quaternion element"
  - case: rig/no_cameras.yaml
    as: rig.yaml
    line: 2
    key: "cameras"
    says: "at least one camera"
    what: "an empty camera list"
  - case: rig/unknown_camera_key.yaml
    as: rig.yaml
    line: 11
    key: "cameras[0].frame_rate_hz"
    says: "unknown key"
    what: "a key the rig does not have"
  - case: rig/duplicate_key.yaml
    as: rig.yaml
    line: 6
    key: "cameras[0].image_width"
    says: "duplicate key (first at line 4)"
    what: "image_width twice"
  - case: rig/missing_matrix.yaml
    as: rig.yaml
    line: 11
    key: "cameras[1].camera_matrix"
    says: "missing key"
    what: "a camera without camera_matrix"
  - case: rig/truncated.yaml
    as: rig.yaml
    line: any
    says: "malformed YAML"
    what: "cut in the middle of the camera matrix"
  - case: rig/camera_name_slash.yaml
    as: rig.yaml
    line: 3
    key: "cameras[0].name"
    says: "non-empty name"
    what: "a camera name with a slash (it becomes a folder name)"
  - case: rig/position_text.yaml
    as: rig.yaml
    line: 9
    key: "cameras[0].position"
    says: "must be a list"
    what: "a position as one text"
  - case: sightings/empty.csv
    as: sightings.csv
    line: 1
    says: "empty file"
    what: "an empty file"
  - case: sightings/header_only_missing_column.csv
    as: sightings.csv
    line: 1
    key: "family"
    says: "wrong header"
    what: "the family column is missing"
  - case: sightings/too_few_columns.csv
    as: sightings.csv
    line: 3
    key: "c3y"
    says: "expected 12 columns"
    what: "a row without its last value"
  - case: sightings/too_many_columns.csv
    as: sightings.csv
    line: 4
    key: "c3y"
    says: "got 13"
    what: "a row with an extra value"
  - case: sightings/truncated_last_row.csv
    as: sightings.csv
    line: 8
    says: "expected 12 columns"
    what: "the file cut in the middle of a row"
  - case: sightings/nan_corner.csv
    as: sightings.csv
    line: 5
    key: "c2x"
    says: "finite"
    what: "a NaN corner"
  - case: sightings/inf_corner.csv
    as: sightings.csv
    line: 6
    key: "c0y"
    says: "finite"
    what: "an infinite corner"
  - case: sightings/huge_corner.csv
    as: sightings.csv
    line: 7
    key: "c0x"
    says: "expected a number"
    what: "a corner beyond double range"
  - case: sightings/text_stamp.csv
    as: sightings.csv
    line: 2
    key: "stamp_ns"
    says: "integer"
    what: "a stamp with a unit"
  - case: sightings/float_stamp.csv
    as: sightings.csv
    line: 2
    key: "stamp_ns"
    says: "integer"
    what: "a stamp in floating point"
  - case: sightings/huge_stamp.csv
    as: sightings.csv
    line: 10
    key: "stamp_ns"
    says: "integer (int64)"
    what: "a stamp beyond int64"
  - case: sightings/unsorted_stamps.csv
    as: sightings.csv
    line: 11
    key: "stamp_ns"
    says: "stamps of camera 'left' must not decrease"
    what: "a left-camera stamp going back in time"
  - case: sightings/negative_tag_id.csv
    as: sightings.csv
    line: 12
    key: "tag_id"
    says: "tag ids are >= 0"
    what: "a negative tag id"
  - case: sightings/fractional_tag_id.csv
    as: sightings.csv
    line: 12
    key: "tag_id"
    says: "integer"
    what: "a tag id 2.0"
  - case: sightings/empty_line.csv
    as: sightings.csv
    line: 9
    says: "empty line between rows"
    what: "an empty line between rows"
  - case: sightings/camera_with_space.csv
    as: sightings.csv
    line: 6
    key: "camera"
    says: "non-empty name"
    what: "a camera name with a space"
  - case: sightings/empty_family.csv
    as: sightings.csv
    line: 6
    key: "family"
    says: "non-empty name"
    what: "an empty family"
  - case: sightings/trailing_junk.csv
    as: sightings.csv
    line: 3
    key: "c3y"
    says: "expected a number"
    what: "a unit after a number"
  - case: sightings/semicolons.csv
    as: sightings.csv
    line: 1
    key: "stamp_ns"
    says: "wrong header"
    what: "a spreadsheet export with semicolons"
  - case: sightings/binary_garbage.csv
    as: sightings.csv
    line: 1
    key: "stamp_ns"
    says: "wrong header"
    what: "binary bytes"
  - case: sightings/camera_not_in_rig.csv
    as: sightings.csv
    line: 14
    key: "camera"
    says: "camera 'middle' is not in rig.yaml"
    level: dataset
    what: "a camera the rig does not have"
  - case: poses/odometry_repeated_stamp.csv
    as: odometry.csv
    line: 5
    key: "stamp_ns"
    says: "strictly increasing"
    what: "two odometry samples at one stamp"
  - case: poses/odometry_unsorted.csv
    as: odometry.csv
    line: 8
    key: "stamp_ns"
    says: "strictly increasing"
    what: "odometry going back in time"
  - case: poses/odometry_seven_columns.csv
    as: odometry.csv
    line: 4
    key: "qw"
    says: "expected 8 columns"
    what: "a row without qw"
  - case: poses/odometry_zero_quaternion.csv
    as: odometry.csv
    line: 6
    key: "qx"
    says: "unit norm"
    what: "a zero quaternion"
  - case: poses/odometry_nan_x.csv
    as: odometry.csv
    line: 7
    key: "x"
    says: "finite"
    what: "a NaN position"
  - case: poses/odometry_huge_value.csv
    as: odometry.csv
    line: 9
    key: "x"
    says: "expected a number"
    what: "a position beyond double range"
  - case: poses/odometry_wxyz_header.csv
    as: odometry.csv
    line: 1
    key: "qx"
    says: "wrong header"
    what: "the quaternion in w,x,y,z order"
  - case: poses/odometry_empty.csv
    as: odometry.csv
    line: 1
    says: "empty file"
    what: "an empty odometry file"
  - case: poses/groundtruth_unsorted.csv
    as: groundtruth.csv
    line: 12
    key: "stamp_ns"
    says: "strictly increasing"
    what: "ground truth going back in time"
  - case: poses/groundtruth_nonunit_quaternion.csv
    as: groundtruth.csv
    line: 3
    key: "qx"
    says: "unit norm"
    what: "qw = 2"
  - case: poses/groundtruth_extra_text_column.csv
    as: groundtruth.csv
    line: 2
    key: "source"
    says: "expected a number"
    what: "an extra column holding text"
  - case: poses/initial_pose_two_rows.csv
    as: initial_pose.csv
    line: 3
    says: "exactly one pose"
    level: dataset
    what: "two initial poses"
  - case: poses/initial_pose_header_only.csv
    as: initial_pose.csv
    line: 1
    says: "exactly one pose"
    level: dataset
    what: "a header and no pose"
  - case: poses/initial_pose_nan_yaw.csv
    as: initial_pose.csv
    line: 2
    key: "qz"
    says: "finite"
    what: "a NaN orientation"
  - case: frames/duplicate_frame.csv
    as: frames.csv
    line: 3
    says: "a second image of camera 'left' at stamp 1000000000"
    what: "two images of one camera at one stamp"
  - case: frames/unsorted.csv
    as: frames.csv
    line: 3
    key: "stamp_ns"
    says: "stamps of camera 'left' must not decrease"
    what: "frames going back in time"
  - case: frames/two_columns.csv
    as: frames.csv
    line: 2
    key: "path"
    says: "expected 3 columns"
    what: "a row without the camera"
  - case: frames/quoted_path.csv
    as: frames.csv
    line: 2
    key: "path"
    says: "not quoted"
    what: "a quoted path"
  - case: frames/missing_image.csv
    as: frames.csv
    line: 2
    key: "path"
    says: "image not found"
    level: dataset
    what: "an image that is not there"
  - case: scenario/unknown_key.yaml
    as: scenario
    line: 3
    key: "route.max_sped"
    says: "unknown key"
    what: "a misspelt route key"
  - case: scenario/speed_out_of_range.yaml
    as: scenario
    line: 3
    key: "route.max_speed"
    what: "a forklift at 99 m/s"
  - case: scenario/malformed.yaml
    as: scenario
    line: any
    says: "malformed YAML"
    what: "an unclosed flow mapping"
  - case: scenario/one_waypoint.yaml
    as: scenario
    line: 3
    key: "route.waypoints"
    says: "at least 2 waypoints"
    what: "a route of one point"
  - case: scenario/extends_missing.yaml
    as: scenario
    line: 1
    key: "extends"
    says: "no_such_warehouse"
    what: "a parent that does not exist"
  - case: scenario/cycle_a.yaml
    as: scenario
    names: cycle_b.yaml
    line: 1
    key: "extends"
    says: "more than 8 deep"
    what: "two scenarios extending each other"
  - case: dataset/missing_map
    as: dataset
    names: map.yaml
    line: 0
    says: "missing file"
    what: "a dataset without map.yaml"
  - case: dataset/missing_odometry
    as: dataset
    names: odometry.csv
    line: 0
    says: "missing file"
    what: "a dataset without odometry.csv"
  - case: dataset/no_sightings_no_frames
    as: dataset
    names: sightings.csv
    line: 0
    says: "needs sightings.csv or frames.csv"
    what: "a dataset with neither sightings nor images"
  - case: rig/width_too_large.yaml
    as: rig.yaml
    line: 12
    key: "cameras[1].image_width"
    says: "must be <= 65536 pixels"
    what: "an image 200000 pixels wide"
  - case: poses/odometry_header_only.csv
    as: odometry.csv
    line: 1
    says: "no odometry samples"
    level: dataset
    what: "odometry with a header and no sample (localize would write an empty estimates file)"
  - case: sightings/header_only.csv
    as: sightings.csv
    line: 1
    says: "no sightings"
    level: tool
    what: "sightings with a header and no row, and no images"
  - case: poses/odometry_jump.csv
    as: odometry.csv
    line: 13
    key: "x"
    says: "the robot moves 1e+06 m in 0.05 s"
    level: dataset
    what: "odometry that jumps 1000 km in one sample (an odometry reset): the estimates would follow it"
  - case: poses/odometry_spin.csv
    as: odometry.csv
    line: 9
    key: "qz"
    says: "the robot turns 2.0944 rad in 0.05 s"
    level: dataset
    what: "odometry that turns 120 deg in 50 ms and back"
# Readable files with bad rows: `visualloc localize` must finish (exit 0),
# print `localize_reports`, and keep its estimates on the base's truth;
# `visualloc calibrate` must print `calibrate_reports` (rows rejected, why).
rejections:
  - case: rejections/sightings_huge_corners.csv
    as: sightings.csv
    localize_reports: "tags seen 40, rejected 13"
    calibrate_reports: "rejected    13 x corners outside the 640x480 image"
    what: "13 rows with a corner at (1e300, -1e300) px"
  - case: rejections/sightings_unknown_tag.csv
    as: sightings.csv
    localize_reports: "tags seen 40, rejected 10"
    calibrate_reports: "rejected    10 x tag tag36h11:77 is not in the map"
    what: "10 rows of a tag id that is not in the map"
  - case: rejections/sightings_degenerate_corners.csv
    as: sightings.csv
    localize_reports: "tags seen 40, rejected 10"
    calibrate_reports: "rejected    10 x degenerate corners"
    what: "10 rows whose four corners are one point"
  - case: rejections/sightings_outside_image.csv
    as: sightings.csv
    localize_reports: "tags seen 40, rejected 10"
    calibrate_reports: "rejected    10 x corners outside the 640x480 image"
    what: "10 rows with corners 5000 px outside the 640x480 image"
  - case: rejections/sightings_repeated_rows.csv
    as: sightings.csv
    localize_reports: "tags seen 30"
    calibrate_reports: "rejected    10 x duplicate of an earlier row"
    what: "10 rows written twice (same stamp, camera and tag)"
