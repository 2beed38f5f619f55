// One camera of the rig in the 3-D view: its view pyramid (translucent faces
// and edges) and the rays to the tags it currently sees. Geometry from the
// core (visualloc/viz/view_geometry.h), in the rig's base frame; this class
// only draws. The rays hang under their own node, which the display places
// where the base frame was when the image was taken (the pyramid follows the
// robot now), so that a ray ends on the tag it saw even while the robot moves.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <OgreColourValue.h>
#include <OgreMaterial.h>
#include <OgreQuaternion.h>
#include <OgreVector3.h>

#include "visualloc/viz/view_geometry.h"

namespace Ogre {
class ManualObject;
class SceneManager;
class SceneNode;
}  // namespace Ogre
namespace rviz {
class BillboardLine;
class MovableText;
}  // namespace rviz

namespace visualloc_rviz {

class CameraViewVisual {
 public:
  struct Ray {
    visualloc::Segment3 segment;  // base frame [m]
    bool accepted = false;        // used by the localizer
  };

  // Adds the pyramid under frustum_parent (the rig's base frame now) and the
  // rays under a node of their own, child of rays_parent (the fixed frame).
  // The pointers are not owned and outlive this.
  CameraViewVisual(Ogre::SceneManager* scene_manager, Ogre::SceneNode* frustum_parent,
                   Ogre::SceneNode* rays_parent, const std::string& name);
  ~CameraViewVisual();
  CameraViewVisual(const CameraViewVisual&) = delete;
  CameraViewVisual& operator=(const CameraViewVisual&) = delete;

  // The pyramid in the base frame, its colour (faces take face_alpha) and the
  // width of its edges [m].
  void setFrustum(const visualloc::ViewFrustum& frustum_base, const Ogre::ColourValue& color, float face_alpha,
                  float line_width_m);
  void setRays(const std::vector<Ray>& rays, const Ogre::ColourValue& used, const Ogre::ColourValue& rejected,
               float line_width_m);
  // Pose of the base frame, in the fixed frame, at the stamp of the rays' image.
  void setRaysBasePose(const Ogre::Vector3& position, const Ogre::Quaternion& orientation);

 private:
  void drawFaces(const Ogre::ColourValue& color);

  Ogre::SceneManager* scene_manager_;
  Ogre::SceneNode* node_;
  Ogre::SceneNode* rays_node_;
  Ogre::SceneNode* label_node_;
  visualloc::ViewFrustum frustum_;
  Ogre::ManualObject* faces_ = nullptr;
  Ogre::MaterialPtr face_material_;
  std::unique_ptr<rviz::BillboardLine> edges_;
  std::unique_ptr<rviz::BillboardLine> rays_;
  std::unique_ptr<rviz::MovableText> label_;
};

}  // namespace visualloc_rviz
