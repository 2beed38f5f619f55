#include "visualloc/camera/rig.h"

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

}  // namespace visualloc
