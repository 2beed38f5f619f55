// The tag frame and the corner order: the one place that pins them.
//
// Tag frame: origin at the tag centre, x right and y up as seen when facing the
// tag, z out of the face towards the viewer. size_m is the edge of the black
// border square. Corner k = 0..3 is libapriltag's det->p[k]; in the tag frame:
//   k=0 (-s/2,-s/2,0)  k=1 (+s/2,-s/2,0)  k=2 (+s/2,+s/2,0)  k=3 (-s/2,+s/2,0)
// i.e. bottom-left, bottom-right, top-right, top-left, counter-clockwise seen
// from the front (clockwise in the image, whose y axis points down).
#pragma once

#include <array>

#include <Eigen/Core>

namespace visualloc {

constexpr int kTagCorners = 4;

// Corner k (0..3) of a tag of edge size_m, in the tag frame [m].
Eigen::Vector3d tagCornerInTag(int k, double size_m);
std::array<Eigen::Vector3d, 4> tagCornersInTag(double size_m);

// Image corners of one tag, pixels, in the order above.
using TagCornersPx = std::array<Eigen::Vector2d, 4>;

}  // namespace visualloc
