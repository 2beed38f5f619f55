#include "camera_view_display.h"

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

#include "ogre_conversion.h"
#include "visualloc/core/error.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/viz/view_geometry.h"

namespace visualloc_rviz {
namespace {

using rviz::StatusProperty;

}  // namespace

CameraViewDisplay::CameraViewDisplay() {
  rig_topic_property_ = new rviz::RosTopicProperty(
      "Rig Topic", "/visualloc/rig", QString::fromStdString(ros::message_traits::datatype<std_msgs::String>()),
      "Latched std_msgs/String with the rig.yaml text (the node's ~rig). Used when Rig File is empty.", this,
      SLOT(updateRigSource()));
  rig_file_property_ = new rviz::StringProperty(
      "Rig File", "", "A rig.yaml file to show instead of the Rig Topic (leave empty to use the topic).", this,
      SLOT(updateRigSource()));
  detections_topic_property_ = new rviz::RosTopicProperty(
      "Detections Topic", "/visualloc/detections",
      QString::fromStdString(ros::message_traits::datatype<visualloc::ImageDetections>()),
      "visualloc/ImageDetections: which camera sees which tags.", this, SLOT(updateDetectionsTopic()));
  length_property_ = new rviz::FloatProperty("Length", 1.0f, "Length of the view pyramids' edges [m].", this,
                                             SLOT(updateAppearance()));
  length_property_->setMin(0.01f);
  line_width_property_ = new rviz::FloatProperty("Line Width", 0.015f, "Width of the edges and rays [m].", this,
                                                 SLOT(updateAppearance()));
  line_width_property_->setMin(0.001f);
  alpha_property_ = new rviz::FloatProperty("Alpha", 0.25f, "Opacity of the pyramids' faces, 0..1.", this,
                                            SLOT(updateAppearance()));
  alpha_property_->setMin(0.f);
  alpha_property_->setMax(1.f);
  color_property_ = new rviz::ColorProperty("Color", QColor(60, 140, 255), "A camera that sees no tag.", this,
                                            SLOT(updateAppearance()));
  active_color_property_ = new rviz::ColorProperty("Active Color", QColor(255, 230, 0),
                                                   "A camera that sees tags.", this, SLOT(updateAppearance()));
  highlight_time_property_ = new rviz::FloatProperty(
      "Highlight Time", 0.5f, "How long [s] a camera stays highlighted after its last image with tags.", this);
  highlight_time_property_->setMin(0.f);
  show_rays_property_ = new rviz::BoolProperty("Show Rays", true, "Rays from each camera to the tags it sees.",
                                               this, SLOT(updateAppearance()));
  used_ray_color_property_ = new rviz::ColorProperty("Used Ray Color", QColor(140, 255, 140),
                                                     "Ray to a tag the localizer used.", this,
                                                     SLOT(updateAppearance()));
  rejected_ray_color_property_ = new rviz::ColorProperty("Rejected Ray Color", QColor(255, 170, 90),
                                                         "Ray to a tag the localizer rejected.", this,
                                                         SLOT(updateAppearance()));
}

CameraViewDisplay::~CameraViewDisplay() {
  rig_sub_.shutdown();
  detections_sub_.shutdown();
  cameras_.clear();
  if (base_node_) scene_manager_->destroySceneNode(base_node_);
}

void CameraViewDisplay::onInitialize() {
  status_.reset(new DisplayStatus(this, "CameraViewDisplay"));
  base_node_ = scene_node_->createChildSceneNode();
}

void CameraViewDisplay::onEnable() {
  updateRigSource();
  subscribeDetections();
}

void CameraViewDisplay::onDisable() {
  rig_sub_.shutdown();
  detections_sub_.shutdown();
}

void CameraViewDisplay::reset() {
  // On "Reset" and when time jumps back: drop the sightings, keep the rig.
  rviz::Display::reset();
  status_->clear();
  detections_received_ = 0;
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    cameras_[i].last_tags = ros::Time();
    cameras_[i].rays.clear();
    draw(i, false);
  }
  if (rig_) {
    status_->set(StatusProperty::Ok, "Rig", std::to_string(rig_->cameras.size()) + " cameras from " + rig_source_);
  }
  if (isEnabled()) {
    updateRigSource();
    subscribeDetections();
  }
}

void CameraViewDisplay::updateRigSource() {
  rig_sub_.shutdown();
  if (!isEnabled()) return;
  const std::string file = rig_file_property_->getStdString();
  if (!file.empty()) {
    try {
      setRig(visualloc::loadRig(file), file);
    } catch (const std::exception& e) {
      cameras_.clear();
      rig_.reset();
      status_->set(StatusProperty::Error, "Rig", e.what());
    }
    return;
  }
  subscribeRig();
}

void CameraViewDisplay::subscribeRig() {
  const std::string topic = rig_topic_property_->getTopicStd();
  if (topic.empty()) {
    status_->set(StatusProperty::Error, "Rig", "no Rig Topic and no Rig File");
    return;
  }
  try {
    rig_sub_ = update_nh_.subscribe(topic, 1, &CameraViewDisplay::onRigText, this);
    if (!rig_) status_->set(StatusProperty::Warn, "Rig", "waiting for the rig on " + topic);
  } catch (const ros::Exception& e) {
    status_->set(StatusProperty::Error, "Rig", std::string("cannot subscribe to ") + topic + ": " + e.what());
  }
}

void CameraViewDisplay::updateDetectionsTopic() {
  if (isEnabled()) subscribeDetections();
}

void CameraViewDisplay::subscribeDetections() {
  detections_sub_.shutdown();
  const std::string topic = detections_topic_property_->getTopicStd();
  if (topic.empty()) {
    status_->set(StatusProperty::Warn, "Detections", "no Detections Topic: no camera is highlighted");
    return;
  }
  try {
    detections_sub_ = update_nh_.subscribe(topic, 20, &CameraViewDisplay::onDetections, this);
    if (detections_received_ == 0) {
      status_->set(StatusProperty::Warn, "Detections", "no message received yet on " + topic);
    }
  } catch (const ros::Exception& e) {
    status_->set(StatusProperty::Error, "Detections", std::string("cannot subscribe to ") + topic + ": " + e.what());
  }
}

void CameraViewDisplay::onRigText(const std_msgs::String::ConstPtr& msg) {
  const std::string source = rig_topic_property_->getTopicStd();
  try {
    setRig(visualloc::parseRig(msg->data, source), source);
  } catch (const std::exception& e) {
    status_->set(StatusProperty::Error, "Rig", std::string("bad rig on ") + source + ": " + e.what());
  }
}

void CameraViewDisplay::setRig(const visualloc::Rig& rig, const std::string& source) {
  cameras_.clear();
  rig_.reset(new visualloc::Rig(rig));
  rig_source_ = source;
  for (const visualloc::RigCamera& c : rig_->cameras) {
    CameraState s;
    s.visual.reset(new CameraViewVisual(scene_manager_, base_node_, scene_node_, c.name));
    cameras_.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < cameras_.size(); ++i) draw(i, false);
  status_->set(StatusProperty::Ok, "Rig", std::to_string(rig_->cameras.size()) + " cameras from " + source);
}

std::vector<CameraViewVisual::Ray> CameraViewDisplay::raysOf(const visualloc::RigCamera& camera,
                                                             const visualloc::ImageDetections& msg) const {
  std::vector<CameraViewVisual::Ray> rays;
  for (const visualloc::DetectedTag& t : msg.tags) {
    CameraViewVisual::Ray ray;
    ray.accepted = t.accepted;
    visualloc::Pose3 T_camera_tag;
    if (fromRosPose(t.pose, &T_camera_tag) && T_camera_tag.translation().norm() > 1e-6) {
      ray.segment = visualloc::rayFromCameraToTag(camera.T_base_camera, T_camera_tag);
    } else {
      // No solved pose: along the ray through the tag's centre pixel, to its
      // distance if known, else to the pyramid's length.
      try {
        visualloc::TagCornersPx corners;
        for (int k = 0; k < visualloc::kTagCorners; ++k) {
          corners[k] = Eigen::Vector2d(t.corners_px[2 * k], t.corners_px[2 * k + 1]);
        }
        const double d = t.distance_m > 0.0 && std::isfinite(t.distance_m) ? t.distance_m
                                                                              : length_property_->getFloat();
        const Eigen::Vector3d end_camera = d * visualloc::tagCentreDirection(camera.model, corners);
        ray.segment = visualloc::Segment3(camera.T_base_camera.translation(), camera.T_base_camera * end_camera);
      } catch (const visualloc::InputError&) {
        continue;  // degenerate corners: nothing sensible to draw
      }
    }
    rays.push_back(ray);
  }
  return rays;
}

void CameraViewDisplay::onDetections(const visualloc::ImageDetections::ConstPtr& msg) {
  ++detections_received_;
  if (!rig_) return;
  const int i = rig_->indexOf(msg->camera);
  if (i < 0) {
    status_->set(StatusProperty::Warn, "Detections",
                 "camera '" + msg->camera + "' on " + detections_topic_property_->getTopicStd() + " is not in the rig");
    return;
  }
  status_->set(StatusProperty::Ok, "Detections", "receiving on " + detections_topic_property_->getTopicStd());
  if (msg->tags.empty()) return;
  CameraState& s = cameras_[i];
  s.last_tags = ros::Time::now();
  s.image_stamp = msg->header.stamp;
  s.rays = raysOf(rig_->cameras[i], *msg);
  draw(i, true);
}

void CameraViewDisplay::draw(std::size_t i, bool highlighted) {
  CameraState& s = cameras_[i];
  const visualloc::RigCamera& camera = rig_->cameras[i];
  const Ogre::ColourValue color =
      highlighted ? active_color_property_->getOgreColor() : color_property_->getOgreColor();
  const float width = line_width_property_->getFloat();
  try {
    const visualloc::ViewFrustum frustum = visualloc::transformFrustum(
        camera.T_base_camera, visualloc::cameraFrustum(camera.model, length_property_->getFloat()));
    s.visual->setFrustum(frustum, color, alpha_property_->getFloat(), highlighted ? 2.f * width : width);
  } catch (const visualloc::InputError& e) {
    status_->set(StatusProperty::Error, "Camera " + camera.name, e.what());
  }
  const bool show_rays = highlighted && show_rays_property_->getBool();
  s.visual->setRays(show_rays ? s.rays : std::vector<CameraViewVisual::Ray>(),
                    used_ray_color_property_->getOgreColor(), rejected_ray_color_property_->getOgreColor(), width);
  s.highlighted = highlighted ? 1 : 0;
}

void CameraViewDisplay::update(float, float) {
  if (!rig_) return;
  Ogre::Vector3 position;
  Ogre::Quaternion orientation;
  if (!context_->getFrameManager()->getTransform(rig_->base_frame, ros::Time(0), position, orientation)) {
    status_->set(StatusProperty::Warn, "Transform",
                 "no transform from the rig's base frame '" + rig_->base_frame + "' to the fixed frame '" +
                     fixed_frame_.toStdString() + "' yet");
    base_node_->setVisible(false);
    return;
  }
  status_->set(StatusProperty::Ok, "Transform", "base frame '" + rig_->base_frame + "'");
  base_node_->setVisible(true);
  base_node_->setPosition(position);
  base_node_->setOrientation(orientation);

  const ros::Time now = ros::Time::now();
  const double hold_s = highlight_time_property_->getFloat();
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    const CameraState& s = cameras_[i];
    const bool highlighted = !s.last_tags.isZero() && (now - s.last_tags).toSec() <= hold_s;
    if ((highlighted ? 1 : 0) != s.highlighted) draw(i, highlighted);
    if (!highlighted) continue;
    Ogre::Vector3 p_then;
    Ogre::Quaternion q_then;
    if (context_->getFrameManager()->getTransform(rig_->base_frame, s.image_stamp, p_then, q_then)) {
      s.visual->setRaysBasePose(p_then, q_then);
    } else {
      s.visual->setRaysBasePose(position, orientation);  // tf no longer (or not yet) has that stamp
    }
  }
}

void CameraViewDisplay::updateAppearance() {
  for (std::size_t i = 0; i < cameras_.size(); ++i) draw(i, cameras_[i].highlighted == 1);
  if (context_) context_->queueRender();
}

}  // namespace visualloc_rviz

PLUGINLIB_EXPORT_CLASS(visualloc_rviz::CameraViewDisplay, rviz::Display)
