// TagMapDisplay: the tags of the visualloc map and what the localizer does
// with them. Map from the node's latched ~tag_map topic (std_msgs/String with
// the map.yaml text) or from a map.yaml file; sightings from the node's
// ~detections (visualloc/ImageDetections). One TagVisual per tag, drawn in
// the map's frame_id (via tf to the fixed frame).
//
// Colours: green = used in a robot-pose measurement within the decay time,
// orange = seen but rejected within it, grey = not seen lately.
//
// Optionally a second map (Survey Map File, e.g. the output of `visualloc
// survey`) drawn next to the current one in the survey colour; a tag whose
// position differs between the two by more than Moved Threshold (the core's
// compareTagMaps / tagMoved, visualloc/survey/map_comparison.h) is drawn in
// the moved colour in both maps.
#pragma once

#include <memory>
#include <string>
#include <vector>

#ifndef Q_MOC_RUN
#include <ros/ros.h>
#include <rviz/display.h>
#include <std_msgs/String.h>

#include "display_status.h"
#include "tag_visual.h"
#include "visualloc/ImageDetections.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/viz/tag_sighting_memory.h"
#endif

namespace Ogre {
class SceneNode;
}
namespace rviz {
class BoolProperty;
class ColorProperty;
class FloatProperty;
class RosTopicProperty;
class StringProperty;
}  // namespace rviz

namespace visualloc_rviz {

class TagMapDisplay : public rviz::Display {
  Q_OBJECT
 public:
  TagMapDisplay();
  ~TagMapDisplay() override;

  void update(float wall_dt, float ros_dt) override;
  void reset() override;

 protected:
  void onInitialize() override;
  void onEnable() override;
  void onDisable() override;

 private Q_SLOTS:
  void updateMapSource();
  void updateDetectionsTopic();
  void updateAppearance();
  void updateDecay();
  void updateSurvey();

 private:
  void subscribeMap();
  void subscribeDetections();
  void onMapText(const std_msgs::String::ConstPtr& msg);
  void onDetections(const visualloc::ImageDetections::ConstPtr& msg);
  // Replaces the map and rebuilds the visuals; reports errors in the status.
  void setMap(const visualloc::TagMap& map, const std::string& source);
  void clearVisuals();
  // Which tags of the current map and of the survey moved (by the threshold).
  void updateMoved();
  Ogre::ColourValue colorOf(visualloc::TagViewState state) const;

  rviz::RosTopicProperty* map_topic_property_;
  rviz::StringProperty* map_file_property_;
  rviz::RosTopicProperty* detections_topic_property_;
  rviz::FloatProperty* label_size_property_;
  rviz::BoolProperty* show_axes_property_;
  rviz::FloatProperty* alpha_property_;
  rviz::FloatProperty* decay_property_;
  rviz::ColorProperty* used_color_property_;
  rviz::ColorProperty* rejected_color_property_;
  rviz::ColorProperty* unseen_color_property_;
  rviz::StringProperty* survey_file_property_;
  rviz::FloatProperty* moved_threshold_property_;
  rviz::ColorProperty* survey_color_property_;
  rviz::ColorProperty* moved_color_property_;

  ros::Subscriber map_sub_;
  ros::Subscriber detections_sub_;
  std::unique_ptr<visualloc::TagMap> map_;
  std::string map_source_;
  std::vector<std::unique_ptr<TagVisual>> visuals_;  // same order as map_->tags()
  visualloc::TagSightingMemory sightings_;
  std::unique_ptr<visualloc::TagMap> survey_;  // the second map, or null
  std::vector<std::unique_ptr<TagVisual>> survey_visuals_;  // same order as survey_->tags()
  std::vector<bool> moved_;         // per current-map tag
  std::vector<bool> survey_moved_;  // per survey tag
  Ogre::SceneNode* map_node_ = nullptr;  // the map frame in the fixed frame
  bool map_shown_ = false;               // map_node_ made visible (and the appearance applied since)
  std::unique_ptr<DisplayStatus> status_;
  long detections_received_ = 0;
  long tags_used_ = 0, tags_rejected_ = 0, tags_not_in_map_ = 0;
};

}  // namespace visualloc_rviz
