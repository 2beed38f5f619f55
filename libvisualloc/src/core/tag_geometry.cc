#include "visualloc/core/tag_geometry.h"

#include <cassert>

namespace visualloc {

Eigen::Vector3d tagCornerInTag(int k, double size_m) {
  assert(k >= 0 && k < kTagCorners);
  static constexpr double kSignX[4] = {-1.0, +1.0, +1.0, -1.0};
  static constexpr double kSignY[4] = {-1.0, -1.0, +1.0, +1.0};
  const double h = 0.5 * size_m;
  return Eigen::Vector3d(kSignX[k] * h, kSignY[k] * h, 0.0);
}

std::array<Eigen::Vector3d, 4> tagCornersInTag(double size_m) {
  return {tagCornerInTag(0, size_m), tagCornerInTag(1, size_m), tagCornerInTag(2, size_m),
          tagCornerInTag(3, size_m)};
}

}  // namespace visualloc
