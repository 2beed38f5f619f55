// CameraViewDisplay: where each camera of the visualloc rig looks. The rig
// from the node's latched ~rig topic (std_msgs/String with the rig.yaml text)
// or a rig.yaml file; one CameraViewVisual per camera, drawn in the rig's
// base_frame (via tf to the fixed frame) from its extrinsics T_base_camera and
// the field of view of its camera model. A camera whose latest image held tags
// (~detections) is highlighted for Highlight Time, with a ray to each tag:
// to the tag's solved pose T_camera_tag, or, when the node could not solve it,
// along the ray through the tag's centre pixel to distance_m. Rays are drawn
// from where the camera was at the image's stamp (tf), falling back to the
// latest pose when tf no longer has that time.
#pragma once

#include <memory>
#include <string>
#include <vector>

#ifndef Q_MOC_RUN
#include <ros/ros.h>
#include <rviz/display.h>
#include <std_msgs/String.h>

#include "camera_view_visual.h"
#include "display_status.h"
#include "visualloc/ImageDetections.h"
#include "visualloc/camera/rig.h"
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

class CameraViewDisplay : public rviz::Display {
  Q_OBJECT
 public:
  CameraViewDisplay();
  ~CameraViewDisplay() override;

  void update(float wall_dt, float ros_dt) override;
  void reset() override;

 protected:
  void onInitialize() override;
  void onEnable() override;
  void onDisable() override;

 private Q_SLOTS:
  void updateRigSource();
  void updateDetectionsTopic();
  void updateAppearance();

 private:
  struct CameraState {
    std::unique_ptr<CameraViewVisual> visual;
    ros::Time last_tags;                       // arrival of its latest image with tags
    ros::Time image_stamp;                     // that image's stamp
    std::vector<CameraViewVisual::Ray> rays;   // to the tags of that image, base frame
    int highlighted = -1;                      // drawn state: -1 not drawn yet, 0 idle, 1 highlighted
  };

  void subscribeRig();
  void subscribeDetections();
  void onRigText(const std_msgs::String::ConstPtr& msg);
  void onDetections(const visualloc::ImageDetections::ConstPtr& msg);
  void setRig(const visualloc::Rig& rig, const std::string& source);
  // Redraws camera i in the given state.
  void draw(std::size_t i, bool highlighted);
  std::vector<CameraViewVisual::Ray> raysOf(const visualloc::RigCamera& camera,
                                            const visualloc::ImageDetections& msg) const;

  rviz::RosTopicProperty* rig_topic_property_;
  rviz::StringProperty* rig_file_property_;
  rviz::RosTopicProperty* detections_topic_property_;
  rviz::FloatProperty* length_property_;
  rviz::FloatProperty* line_width_property_;
  rviz::FloatProperty* alpha_property_;
  rviz::ColorProperty* color_property_;
  rviz::ColorProperty* active_color_property_;
  rviz::FloatProperty* highlight_time_property_;
  rviz::BoolProperty* show_rays_property_;
  rviz::ColorProperty* used_ray_color_property_;
  rviz::ColorProperty* rejected_ray_color_property_;

  ros::Subscriber rig_sub_;
  ros::Subscriber detections_sub_;
  std::unique_ptr<visualloc::Rig> rig_;
  std::string rig_source_;
  std::vector<CameraState> cameras_;     // same order as rig_->cameras
  Ogre::SceneNode* base_node_ = nullptr;  // the rig's base frame in the fixed frame
  std::unique_ptr<DisplayStatus> status_;
  long detections_received_ = 0;
};

}  // namespace visualloc_rviz
