#include "tag_visual.h"

#include <algorithm>

#include <OgreManualObject.h>
#include <OgreMaterialManager.h>
#include <OgreResourceGroupManager.h>
#include <OgreSceneManager.h>
#include <OgreSceneNode.h>
#include <OgreTechnique.h>
#include <rviz/ogre_helpers/axes.h>
#include <rviz/ogre_helpers/billboard_line.h>
#include <rviz/ogre_helpers/movable_text.h>

#include "ogre_conversion.h"

namespace visualloc_rviz {
namespace {
int g_tag_visual_count = 0;  // unique Ogre names (GUI thread only)
}  // namespace

TagVisual::TagVisual(Ogre::SceneManager* scene_manager, Ogre::SceneNode* parent_node,
                     const visualloc::MapTag& tag, const std::string& label)
    : scene_manager_(scene_manager),
      node_(parent_node->createChildSceneNode()),
      label_node_(nullptr),
      outline_(visualloc::tagOutlineInMap(tag)),
      size_m_(tag.size_m) {
  const Ogre::Quaternion q = orientationFromAxes(outline_.x_axis, outline_.y_axis, outline_.z_axis);
  const std::string id = "visualloc_tag_" + std::to_string(g_tag_visual_count++);

  square_material_ = Ogre::MaterialManager::getSingleton().create(
      id + "_material", Ogre::ResourceGroupManager::DEFAULT_RESOURCE_GROUP_NAME);
  square_material_->setReceiveShadows(false);
  square_material_->getTechnique(0)->setLightingEnabled(false);
  square_material_->setCullingMode(Ogre::CULL_NONE);
  square_ = scene_manager_->createManualObject(id + "_square");
  square_->setDynamic(true);
  node_->attachObject(square_);

  // The black border, drawn 1 mm in front of the face.
  border_.reset(new rviz::BillboardLine(scene_manager_, node_));
  border_->setMaxPointsPerLine(5);
  border_->setLineWidth(static_cast<float>(0.04 * size_m_));
  border_->setColor(0.05f, 0.05f, 0.05f, 1.f);
  const Eigen::Vector3d lift = 0.001 * outline_.z_axis;
  for (int k = 0; k <= visualloc::kTagCorners; ++k) {
    border_->addPoint(toOgre(outline_.corners[k % visualloc::kTagCorners] + lift));
  }

  axes_.reset(new rviz::Axes(scene_manager_, node_, static_cast<float>(0.6 * size_m_),
                             static_cast<float>(0.05 * size_m_)));
  axes_->setPosition(toOgre(outline_.centre));
  axes_->setOrientation(q);

  label_node_ = node_->createChildSceneNode();
  label_.reset(new rviz::MovableText(label));
  label_->setTextAlignment(rviz::MovableText::H_CENTER, rviz::MovableText::V_ABOVE);
  label_->setColor(Ogre::ColourValue::White);
  label_node_->attachObject(label_.get());
  setLabelSize(0.15f);
  setColor(Ogre::ColourValue(0.6f, 0.6f, 0.6f, 1.f));
}

TagVisual::~TagVisual() {
  axes_.reset();
  border_.reset();
  label_node_->detachAllObjects();
  label_.reset();
  scene_manager_->destroySceneNode(label_node_);
  node_->detachAllObjects();
  scene_manager_->destroyManualObject(square_);
  Ogre::MaterialManager::getSingleton().remove(square_material_);
  scene_manager_->destroySceneNode(node_);
}

void TagVisual::setColor(const Ogre::ColourValue& color) {
  if (color == color_) return;
  color_ = color;
  const bool translucent = color.a < 0.999f;
  square_material_->setSceneBlending(translucent ? Ogre::SBT_TRANSPARENT_ALPHA : Ogre::SBT_REPLACE);
  square_material_->setDepthWriteEnabled(!translucent);
  // Two triangles over corners 0-1-2 and 0-2-3 (counter-clockwise from the front).
  square_->clear();
  square_->begin(square_material_->getName(), Ogre::RenderOperation::OT_TRIANGLE_LIST,
                 Ogre::ResourceGroupManager::DEFAULT_RESOURCE_GROUP_NAME);
  for (int k : {0, 1, 2, 0, 2, 3}) {
    square_->position(toOgre(outline_.corners[k]));
    square_->colour(color);
  }
  square_->end();
}

void TagVisual::setLabelSize(float height_m) {
  label_node_->setVisible(height_m > 0.f);
  if (height_m <= 0.f) return;
  label_->setCharacterHeight(height_m);
  // Above the top edge (tag +y), a little in front of the face.
  label_node_->setPosition(
      toOgre(outline_.centre + (0.5 * size_m_ + 0.02) * outline_.y_axis + 0.01 * outline_.z_axis));
}

void TagVisual::setAxesVisible(bool visible) { axes_->getSceneNode()->setVisible(visible); }

}  // namespace visualloc_rviz
