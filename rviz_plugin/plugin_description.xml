<library path="lib/libvisualloc_rviz">
  <class name="visualloc/TagMapDisplay" type="visualloc_rviz::TagMapDisplay" base_class_type="rviz::Display">
    <description>
      Every tag of the visualloc map (latched ~tag_map topic or a map.yaml file) as a square of its true
      size with its id and axes, coloured by what the localizer did with it lately: used (green),
      seen but rejected (orange), not seen (grey).
    </description>
  </class>
  <class name="visualloc/CameraViewDisplay" type="visualloc_rviz::CameraViewDisplay" base_class_type="rviz::Display">
    <description>
      The view pyramid of every camera of the visualloc rig (latched ~rig topic or a rig.yaml file),
      from its intrinsics and extrinsics, drawn in the rig's base frame; highlighted while the camera
      sees tags, with a ray to each tag it sees (green: used, orange: rejected).
    </description>
  </class>
</library>
