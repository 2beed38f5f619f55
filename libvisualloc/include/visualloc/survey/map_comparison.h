// Comparing two tag maps of the same building: which tags moved, which are
// new, which are gone (a survey against the map in use; the rviz tag map
// display highlights the moved ones), and the rigid transform that best
// lays one map's tags onto the other's.
//
// Frames: both maps' poses T_map_tag; a displacement is expressed in the
// first map's frame. Units: metres, radians.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

struct TagDisplacement {
  std::string family;
  int id = 0;
  bool in_current = false;  // the tag is in the first map
  bool in_other = false;    // and in the second
  // Both present: t_other - t_current [m], its norm, and the angle of
  // R_current^T R_other [rad]; zero otherwise.
  Eigen::Vector3d delta_m = Eigen::Vector3d::Zero();
  double position_m = 0.0;
  double rotation_rad = 0.0;
};

// One entry per tag of either map: the first map's tags in its order, then
// the tags only the second map has, in its order.
std::vector<TagDisplacement> compareTagMaps(const TagMap& current, const TagMap& other);

// Moved: in both maps, and the position changed by more than threshold_m or
// the orientation by more than threshold_rad (a threshold <= 0 is not used).
bool tagMoved(const TagDisplacement& d, double threshold_m, double threshold_rad);

// The rigid transform T_a_b (rotation + translation, no scale) that
// minimizes sum |p_a - T_a_b p_b|^2 over the corresponding points (Umeyama
// / Kabsch). Needs >= 3 points not on one line (a tag's 4 corners are);
// with fewer it returns a pure translation between the centroids (identity
// when empty).
Pose3 fitRigidTransform(const std::vector<Eigen::Vector3d>& points_a, const std::vector<Eigen::Vector3d>& points_b);

}  // namespace visualloc
