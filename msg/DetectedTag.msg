# One tag seen in one image, and what the localizer made of it.
# (Not "TagDetection": the C++ namespace of this package's messages is `visualloc`,
# where the core already has a struct visualloc::TagDetection.)
# Corners in raw (distorted) pixels of the camera, OpenCV / CameraInfo convention
# (the centre of pixel (0,0) is at (0,0)), in libapriltag's order (design.md):
# k = 0..3 are the tag-frame points (-s/2,-s/2), (+s/2,-s/2), (+s/2,+s/2), (-s/2,+s/2).
string family                 # e.g. tag36h11
int32 id
float64[8] corners_px         # c0x, c0y, c1x, c1y, c2x, c2y, c3x, c3y
bool accepted                 # used in the robot-pose measurement
string reason                 # "used", "not_in_map", "outlier", "high_residual", ...
float64 residual_rms_px       # reprojection RMS of its corners at the solution [px]
float64 distance_m            # camera to tag centre [m]
geometry_msgs/Pose pose       # T_camera_tag: the tag frame in the camera's optical frame
