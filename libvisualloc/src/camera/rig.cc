#include "visualloc/camera/rig.h"

#include "visualloc/core/error.h"

namespace visualloc {

int Rig::indexOf(const std::string& name) const {
  for (std::size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

const RigCamera* Rig::find(const std::string& name) const {
  const int i = indexOf(name);
  return i < 0 ? nullptr : &cameras[i];
}

CameraModel perturbIntrinsic(const CameraModel& model, int k, double delta) {
  CameraIntrinsics in = model.intrinsics();
  switch (k) {
    case 0: in.fx += delta; break;
    case 1: in.fy += delta; break;
    case 2: in.cx += delta; break;
    case 3: in.cy += delta; break;
    default:
      if (k < 0 || k - 4 >= static_cast<int>(in.coefficients.size()))
        throw InputError("", 0, "intrinsics_sigma", "no intrinsic with index " + std::to_string(k));
      in.coefficients[static_cast<std::size_t>(k - 4)] += delta;
  }
  return CameraModel(in);
}

}  // namespace visualloc
