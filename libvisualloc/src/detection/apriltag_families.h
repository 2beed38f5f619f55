// Internal: the libapriltag tag families this project supports, by name.
// Shared by the detector, the synthetic renderer and `visualloc bench`.
#pragma once

#include <memory>
#include <string>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>

namespace visualloc::apriltag_families {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

inline const FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
};

// The entry called `name`, or nullptr.
inline const FamilyEntry* findFamily(const std::string& name) {
  for (const auto& f : kFamilies)
    if (name == f.name) return &f;
  return nullptr;
}

// An owned family object (destroyed with its family's destroy function).
struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* f) const {
    if (f && destroy) destroy(f);
  }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

// nullptr for an unknown name.
inline FamilyPtr create(const std::string& name) {
  const FamilyEntry* e = findFamily(name);
  if (!e) return FamilyPtr(nullptr, FamilyDeleter{});
  return FamilyPtr(e->create(), FamilyDeleter{e->destroy});
}

}  // namespace visualloc::apriltag_families
