#include "camera_view_visual.h"

#include <OgreManualObject.h>
#include <OgreMaterialManager.h>
#include <OgreResourceGroupManager.h>
#include <OgreSceneManager.h>
#include <OgreSceneNode.h>
#include <OgreTechnique.h>
#include <rviz/ogre_helpers/billboard_line.h>
#include <rviz/ogre_helpers/movable_text.h>

#include "ogre_conversion.h"

namespace visualloc_rviz {
namespace {
int g_visual_count = 0;  // unique Ogre names (GUI thread only)
}  // namespace

CameraViewVisual::CameraViewVisual(Ogre::SceneManager* scene_manager, Ogre::SceneNode* frustum_parent,
                                   Ogre::SceneNode* rays_parent, const std::string& name)
    : scene_manager_(scene_manager),
      node_(frustum_parent->createChildSceneNode()),
      rays_node_(rays_parent->createChildSceneNode()) {
  const std::string id = "visualloc_camera_view_" + std::to_string(g_visual_count++);
  // Faces: unlit, vertex-coloured, translucent, visible from both sides, and
  // not writing depth so that what is behind them still shows.
  face_material_ = Ogre::MaterialManager::getSingleton().create(
      id + "_material", Ogre::ResourceGroupManager::DEFAULT_RESOURCE_GROUP_NAME);
  face_material_->setReceiveShadows(false);
  face_material_->getTechnique(0)->setLightingEnabled(false);
  face_material_->setCullingMode(Ogre::CULL_NONE);
  face_material_->setSceneBlending(Ogre::SBT_TRANSPARENT_ALPHA);
  face_material_->setDepthWriteEnabled(false);
  faces_ = scene_manager_->createManualObject(id + "_faces");
  faces_->setDynamic(true);
  node_->attachObject(faces_);

  edges_.reset(new rviz::BillboardLine(scene_manager_, node_));
  rays_.reset(new rviz::BillboardLine(scene_manager_, rays_node_));

  label_node_ = node_->createChildSceneNode();
  label_.reset(new rviz::MovableText(name));
  label_->setTextAlignment(rviz::MovableText::H_CENTER, rviz::MovableText::V_ABOVE);
  label_->setCharacterHeight(0.1f);
  label_node_->attachObject(label_.get());
}

CameraViewVisual::~CameraViewVisual() {
  edges_.reset();
  rays_.reset();
  label_node_->detachAllObjects();
  label_.reset();
  scene_manager_->destroySceneNode(label_node_);
  node_->detachAllObjects();
  scene_manager_->destroyManualObject(faces_);
  Ogre::MaterialManager::getSingleton().remove(face_material_);
  scene_manager_->destroySceneNode(node_);
  scene_manager_->destroySceneNode(rays_node_);
}

void CameraViewVisual::setRaysBasePose(const Ogre::Vector3& position, const Ogre::Quaternion& orientation) {
  rays_node_->setPosition(position);
  rays_node_->setOrientation(orientation);
}

void CameraViewVisual::setFrustum(const visualloc::ViewFrustum& frustum_base, const Ogre::ColourValue& color,
                                  float face_alpha, float line_width_m) {
  frustum_ = frustum_base;
  Ogre::ColourValue face = color;
  face.a = face_alpha;
  drawFaces(face);

  const std::vector<visualloc::Segment3> edges = visualloc::frustumEdges(frustum_);
  edges_->clear();
  edges_->setMaxPointsPerLine(2);
  edges_->setNumLines(static_cast<uint32_t>(edges.size()));
  edges_->setLineWidth(line_width_m);
  edges_->setColor(color.r, color.g, color.b, 1.f);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (i > 0) edges_->newLine();
    edges_->addPoint(toOgre(edges[i].first));
    edges_->addPoint(toOgre(edges[i].second));
  }

  // The name over the top edge of the pyramid's mouth.
  label_->setColor(color);
  label_node_->setPosition(toOgre(0.5 * (frustum_.rim[0] + frustum_.rim[2])));
}

void CameraViewVisual::drawFaces(const Ogre::ColourValue& color) {
  faces_->clear();
  faces_->begin(face_material_->getName(), Ogre::RenderOperation::OT_TRIANGLE_LIST,
                Ogre::ResourceGroupManager::DEFAULT_RESOURCE_GROUP_NAME);
  for (const auto& tri : visualloc::frustumFaces(frustum_)) {
    for (const Eigen::Vector3d& p : tri) {
      faces_->position(toOgre(p));
      faces_->colour(color);
    }
  }
  faces_->end();
}

void CameraViewVisual::setRays(const std::vector<Ray>& rays, const Ogre::ColourValue& used,
                               const Ogre::ColourValue& rejected, float line_width_m) {
  rays_->clear();
  if (rays.empty()) return;
  rays_->setMaxPointsPerLine(2);
  rays_->setNumLines(static_cast<uint32_t>(rays.size()));
  rays_->setLineWidth(line_width_m);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (i > 0) rays_->newLine();
    const Ogre::ColourValue& c = rays[i].accepted ? used : rejected;
    rays_->addPoint(toOgre(rays[i].segment.first), c);
    rays_->addPoint(toOgre(rays[i].segment.second), c);
  }
}

}  // namespace visualloc_rviz
