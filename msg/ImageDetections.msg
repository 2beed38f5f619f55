# The tags of one image of one camera and what the localizer did with them.
std_msgs/Header header        # stamp: the image's stamp; frame_id: the camera's optical frame
string camera                 # the camera's name in the rig
DetectedTag[] tags
bool measured                 # a robot-pose measurement could be solved from the tags
bool applied                  # the filter took it (false: gated out, too old, ...)
string outcome                # "applied", "gated", "initialized", "no_tags", "bad_image: ...", ...
