// One tag of the map in the 3-D view: a square of the tag's true size at its
// pose, a dark outline along its black border, its id as a text label above
// it and its axes (rviz::Axes: red x, green y, blue z). Geometry from the core
// (visualloc/viz/view_geometry.h); this class only draws. The square is unlit
// (flat colour, visible from both sides), so that its colour reads as the
// legend says whatever the viewing angle.
#pragma once

#include <memory>
#include <string>

#include <OgreColourValue.h>
#include <OgreMaterial.h>

#include "visualloc/map/tag_map.h"
#include "visualloc/viz/view_geometry.h"

namespace Ogre {
class ManualObject;
class SceneManager;
class SceneNode;
}  // namespace Ogre
namespace rviz {
class Axes;
class BillboardLine;
class MovableText;
}  // namespace rviz

namespace visualloc_rviz {

class TagVisual {
 public:
  // Adds the tag under parent_node (whose frame is the map's). Both pointers
  // are not owned and outlive this. Throws visualloc::InputError on a tag
  // with a bad size.
  TagVisual(Ogre::SceneManager* scene_manager, Ogre::SceneNode* parent_node, const visualloc::MapTag& tag,
            const std::string& label);
  ~TagVisual();
  TagVisual(const TagVisual&) = delete;
  TagVisual& operator=(const TagVisual&) = delete;

  // Fill colour of the square, alpha included.
  void setColor(const Ogre::ColourValue& color);
  // Label height [m]; <= 0 hides the label.
  void setLabelSize(float height_m);
  void setAxesVisible(bool visible);

 private:
  Ogre::SceneManager* scene_manager_;
  Ogre::SceneNode* node_;        // the tag's own node, child of the map node
  Ogre::SceneNode* label_node_;  // above the tag's top edge
  visualloc::TagOutline outline_;
  double size_m_;
  Ogre::ManualObject* square_ = nullptr;
  Ogre::MaterialPtr square_material_;
  std::unique_ptr<rviz::BillboardLine> border_;
  std::unique_ptr<rviz::Axes> axes_;
  std::unique_ptr<rviz::MovableText> label_;
  Ogre::ColourValue color_{0.f, 0.f, 0.f, 0.f};
};

}  // namespace visualloc_rviz
