#include "tag_map_display.h"

#include <OgreSceneManager.h>
#include <OgreSceneNode.h>
#include <pluginlib/class_list_macros.hpp>
#include <rviz/display_context.h>
#include <rviz/frame_manager.h>
#include <rviz/properties/bool_property.h>
#include <rviz/properties/color_property.h>
#include <rviz/properties/float_property.h>
#include <rviz/properties/ros_topic_property.h>
#include <rviz/properties/string_property.h>

#include "visualloc/core/error.h"
#include "visualloc/core/tag_id.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/survey/map_comparison.h"

namespace visualloc_rviz {
namespace {

using rviz::StatusProperty;

visualloc::TimeNs nowNs() { return static_cast<visualloc::TimeNs>(ros::Time::now().toNSec()); }

}  // namespace

TagMapDisplay::TagMapDisplay() {
  map_topic_property_ = new rviz::RosTopicProperty(
      "Map Topic", "/visualloc/tag_map", QString::fromStdString(ros::message_traits::datatype<std_msgs::String>()),
      "Latched std_msgs/String with the map.yaml text (the node's ~tag_map). Used when Map File is empty.", this,
      SLOT(updateMapSource()));
  map_file_property_ = new rviz::StringProperty(
      "Map File", "", "A map.yaml file to show instead of the Map Topic (leave empty to use the topic).", this,
      SLOT(updateMapSource()));
  detections_topic_property_ = new rviz::RosTopicProperty(
      "Detections Topic", "/visualloc/detections",
      QString::fromStdString(ros::message_traits::datatype<visualloc::ImageDetections>()),
      "visualloc/ImageDetections: the tags of each image and whether the localizer used them.", this,
      SLOT(updateDetectionsTopic()));
  label_size_property_ = new rviz::FloatProperty("Label Size", 0.15f, "Height of the id labels [m]; 0 hides them.",
                                                 this, SLOT(updateAppearance()));
  label_size_property_->setMin(0.f);
  show_axes_property_ =
      new rviz::BoolProperty("Show Axes", true, "Tag frame axes: red x, green y, blue z (out of the face).", this,
                             SLOT(updateAppearance()));
  alpha_property_ = new rviz::FloatProperty("Alpha", 0.9f, "Opacity of the tag squares, 0..1.", this,
                                            SLOT(updateAppearance()));
  alpha_property_->setMin(0.f);
  alpha_property_->setMax(1.f);
  decay_property_ = new rviz::FloatProperty(
      "Decay Time", 1.0f, "How long [s] a tag keeps the colour of its last sighting; 0 keeps it forever.", this,
      SLOT(updateDecay()));
  decay_property_->setMin(0.f);
  used_color_property_ = new rviz::ColorProperty("Used Color", QColor(40, 210, 60),
                                                 "Seen and used in a robot-pose measurement.", this,
                                                 SLOT(updateAppearance()));
  rejected_color_property_ = new rviz::ColorProperty(
      "Rejected Color", QColor(255, 110, 0), "Seen, but rejected (outlier, high residual, ...).", this,
      SLOT(updateAppearance()));
  unseen_color_property_ = new rviz::ColorProperty("Unseen Color", QColor(150, 150, 150),
                                                   "Not seen within the decay time.", this, SLOT(updateAppearance()));
  survey_file_property_ = new rviz::StringProperty(
      "Survey Map File", "",
      "A second map.yaml (e.g. from `visualloc survey`) drawn next to the current one, in the same frame; "
      "empty: none.",
      this, SLOT(updateSurvey()));
  moved_threshold_property_ = new rviz::FloatProperty(
      "Moved Threshold", 0.05f, "A tag whose position differs between the two maps by more than this [m] is moved.",
      this, SLOT(updateSurvey()));
  moved_threshold_property_->setMin(0.f);
  survey_color_property_ = new rviz::ColorProperty("Survey Color", QColor(60, 120, 255), "Tags of the survey map.",
                                                   this, SLOT(updateAppearance()));
  moved_color_property_ = new rviz::ColorProperty(
      "Moved Color", QColor(230, 0, 200), "Moved tags (in both maps).", this, SLOT(updateAppearance()));
}

TagMapDisplay::~TagMapDisplay() {
  map_sub_.shutdown();
  detections_sub_.shutdown();
  clearVisuals();
  survey_visuals_.clear();
  if (map_node_) scene_manager_->destroySceneNode(map_node_);
}

void TagMapDisplay::onInitialize() {
  status_.reset(new DisplayStatus(this, "TagMapDisplay"));
  map_node_ = scene_node_->createChildSceneNode();
  updateDecay();
}

void TagMapDisplay::onEnable() {
  map_shown_ = false;  // rviz showed scene_node_ and all below it: apply the appearance again
  updateMapSource();
  updateSurvey();
  subscribeDetections();
}

void TagMapDisplay::onDisable() {
  map_sub_.shutdown();
  detections_sub_.shutdown();
}

void TagMapDisplay::reset() {
  // rviz calls this on "Reset" and when time jumps back (a bag loop): forget
  // the sightings, keep the map (its topic is latched: it will not come again).
  rviz::Display::reset();
  status_->clear();
  sightings_.clear();
  detections_received_ = tags_used_ = tags_rejected_ = tags_not_in_map_ = 0;
  if (map_) {
    status_->set(StatusProperty::Ok, "Map", std::to_string(map_->size()) + " tags from " + map_source_);
  }
  if (isEnabled()) {
    updateMapSource();
    subscribeDetections();
  }
}

void TagMapDisplay::updateMapSource() {
  map_sub_.shutdown();
  if (!isEnabled()) return;
  const std::string file = map_file_property_->getStdString();
  if (!file.empty()) {
    try {
      setMap(visualloc::loadTagMap(file), file);
    } catch (const std::exception& e) {
      clearVisuals();
      map_.reset();
      status_->set(StatusProperty::Error, "Map", e.what());
    }
    return;
  }
  subscribeMap();
}

void TagMapDisplay::subscribeMap() {
  const std::string topic = map_topic_property_->getTopicStd();
  if (topic.empty()) {
    status_->set(StatusProperty::Error, "Map", "no Map Topic and no Map File");
    return;
  }
  try {
    map_sub_ = update_nh_.subscribe(topic, 1, &TagMapDisplay::onMapText, this);
    if (!map_) status_->set(StatusProperty::Warn, "Map", "waiting for the map on " + topic);
  } catch (const ros::Exception& e) {
    status_->set(StatusProperty::Error, "Map", std::string("cannot subscribe to ") + topic + ": " + e.what());
  }
}

void TagMapDisplay::updateDetectionsTopic() {
  if (isEnabled()) subscribeDetections();
}

void TagMapDisplay::subscribeDetections() {
  detections_sub_.shutdown();
  const std::string topic = detections_topic_property_->getTopicStd();
  if (topic.empty()) {
    status_->set(StatusProperty::Warn, "Detections", "no Detections Topic: every tag shows as not seen");
    return;
  }
  try {
    detections_sub_ = update_nh_.subscribe(topic, 20, &TagMapDisplay::onDetections, this);
    if (detections_received_ == 0) {
      status_->set(StatusProperty::Warn, "Detections", "no message received yet on " + topic);
    }
  } catch (const ros::Exception& e) {
    status_->set(StatusProperty::Error, "Detections", std::string("cannot subscribe to ") + topic + ": " + e.what());
  }
}

void TagMapDisplay::onMapText(const std_msgs::String::ConstPtr& msg) {
  const std::string source = map_topic_property_->getTopicStd();
  try {
    setMap(visualloc::parseTagMap(msg->data, source), source);
  } catch (const std::exception& e) {
    // Keep showing the last good map, if any; say why the new one is not shown.
    status_->set(StatusProperty::Error, "Map", std::string("bad map on ") + source + ": " + e.what());
  }
}

void TagMapDisplay::setMap(const visualloc::TagMap& map, const std::string& source) {
  std::vector<std::unique_ptr<TagVisual>> visuals;
  for (const visualloc::MapTag& tag : map.tags()) {
    // A tag of a family other than the map's default is labelled with its family.
    const std::string label =
        tag.family == map.default_family ? std::to_string(tag.id) : visualloc::TagId{tag.family, tag.id}.toString();
    visuals.emplace_back(new TagVisual(scene_manager_, map_node_, tag, label));  // throws on a bad size
  }
  clearVisuals();
  visuals_ = std::move(visuals);
  map_.reset(new visualloc::TagMap(map));
  map_source_ = source;
  updateMoved();
  updateAppearance();
  status_->set(StatusProperty::Ok, "Map", std::to_string(map_->size()) + " tags from " + source);
}

void TagMapDisplay::clearVisuals() { visuals_.clear(); }

void TagMapDisplay::updateSurvey() {
  if (!status_ || !map_node_) return;  // before onInitialize (rviz loading a config)
  survey_visuals_.clear();
  survey_.reset();
  const std::string file = survey_file_property_->getStdString();
  if (file.empty()) {
    status_->set(StatusProperty::Ok, "Survey", "none (Survey Map File is empty)");
  } else {
    try {
      const visualloc::TagMap survey = visualloc::loadTagMap(file);
      std::vector<std::unique_ptr<TagVisual>> visuals;
      for (const visualloc::MapTag& tag : survey.tags())
        visuals.emplace_back(new TagVisual(scene_manager_, map_node_, tag, std::to_string(tag.id) + "'"));
      survey_visuals_ = std::move(visuals);
      survey_.reset(new visualloc::TagMap(survey));
    } catch (const std::exception& e) {
      survey_visuals_.clear();
      status_->set(StatusProperty::Error, "Survey", e.what());
    }
  }
  updateMoved();
  updateAppearance();
}

void TagMapDisplay::updateMoved() {
  moved_.assign(map_ ? map_->size() : 0, false);
  survey_moved_.assign(survey_ ? survey_->size() : 0, false);
  if (!map_ || !survey_ || !status_) return;
  int moved = 0;
  for (const visualloc::TagDisplacement& d : visualloc::compareTagMaps(*map_, *survey_)) {
    if (!visualloc::tagMoved(d, moved_threshold_property_->getFloat(), 0.0)) continue;
    ++moved;
    const visualloc::MapTag* a = map_->find(d.family, d.id);
    const visualloc::MapTag* b = survey_->find(d.family, d.id);
    moved_[a - map_->tags().data()] = true;
    survey_moved_[b - survey_->tags().data()] = true;
  }
  status_->set(moved ? StatusProperty::Warn : StatusProperty::Ok, "Survey",
               std::to_string(survey_->size()) + " tags from " + survey_file_property_->getStdString() + ", " +
                   std::to_string(moved) + " moved beyond " +
                   std::to_string(moved_threshold_property_->getFloat()).substr(0, 5) + " m");
}

void TagMapDisplay::onDetections(const visualloc::ImageDetections::ConstPtr& msg) {
  // Sightings are stamped with their arrival: the decay is about what the
  // viewer sees now, not about image latency.
  const visualloc::TimeNs now = nowNs();
  ++detections_received_;
  for (const visualloc::DetectedTag& t : msg->tags) {
    if (map_ && !map_->find(t.family, t.id)) {
      ++tags_not_in_map_;
      continue;
    }
    sightings_.record(t.family, t.id, t.accepted, now);
    ++(t.accepted ? tags_used_ : tags_rejected_);
  }
  status_->set(StatusProperty::Ok, "Detections",
               "receiving on " + detections_topic_property_->getTopicStd());
}

void TagMapDisplay::update(float, float) {
  if (!map_) return;
  Ogre::Vector3 position;
  Ogre::Quaternion orientation;
  if (!context_->getFrameManager()->getTransform(map_->frame_id, ros::Time(0), position, orientation)) {
    status_->set(StatusProperty::Warn, "Transform",
                 "no transform from the map frame '" + map_->frame_id + "' to the fixed frame '" +
                     fixed_frame_.toStdString() + "' yet");
    map_node_->setVisible(false);
    map_shown_ = false;
    return;
  }
  status_->set(StatusProperty::Ok, "Transform", "map frame '" + map_->frame_id + "'");
  if (!map_shown_) {
    // setVisible cascades to every child: it would show the labels and axes
    // hidden by Label Size 0 / Show Axes off (found by test/rviz_demo_test.sh's
    // content check); hence once, and the appearance applied again after it.
    map_node_->setVisible(true);
    map_shown_ = true;
    updateAppearance();
  }
  map_node_->setPosition(position);
  map_node_->setOrientation(orientation);

  const visualloc::TimeNs now = nowNs();
  const std::vector<visualloc::MapTag>& tags = map_->tags();
  Ogre::ColourValue moved = moved_color_property_->getOgreColor();
  moved.a = alpha_property_->getFloat();
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const bool is_moved = i < moved_.size() && moved_[i];
    visuals_[i]->setColor(is_moved ? moved : colorOf(sightings_.state(tags[i].family, tags[i].id, now)));
  }
  Ogre::ColourValue survey = survey_color_property_->getOgreColor();
  survey.a = alpha_property_->getFloat();
  for (std::size_t i = 0; i < survey_visuals_.size(); ++i)
    survey_visuals_[i]->setColor(i < survey_moved_.size() && survey_moved_[i] ? moved : survey);
}

Ogre::ColourValue TagMapDisplay::colorOf(visualloc::TagViewState state) const {
  Ogre::ColourValue c;
  switch (state) {
    case visualloc::TagViewState::kUsed:
      c = used_color_property_->getOgreColor();
      break;
    case visualloc::TagViewState::kRejected:
      c = rejected_color_property_->getOgreColor();
      break;
    case visualloc::TagViewState::kNotSeen:
      c = unseen_color_property_->getOgreColor();
      break;
  }
  c.a = alpha_property_->getFloat();
  return c;
}

void TagMapDisplay::updateAppearance() {
  for (auto& v : survey_visuals_) {
    v->setLabelSize(label_size_property_->getFloat());
    v->setAxesVisible(show_axes_property_->getBool());
  }
  for (auto& v : visuals_) {
    v->setLabelSize(label_size_property_->getFloat());
    v->setAxesVisible(show_axes_property_->getBool());
  }
  if (context_) context_->queueRender();
}

void TagMapDisplay::updateDecay() { sightings_.setDecay(visualloc::secondsToNs(decay_property_->getFloat())); }

}  // namespace visualloc_rviz

PLUGINLIB_EXPORT_CLASS(visualloc_rviz::TagMapDisplay, rviz::Display)
