// Fuzz entry of the CSV readers (io/csv_files.h): the first byte picks the
// kind, the rest is the file's text. Oracle beyond "no crash": what a reader
// returns obeys the rules it checks (finite, unit quaternions, stamp order).
#include <cmath>
#include <map>
#include <string>

#include "fuzz_entries.h"
#include "visualloc/core/error.h"
#include "visualloc/io/csv_files.h"

namespace visualloc {
namespace fuzz {

Outcome csvFile(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return Outcome::kIgnored;
  const int kind = data[0] % 3;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (kind == 0) {
      std::map<std::string, TimeNs> last;
      for (const Sighting& s : parseSightingsCsv(text, "fuzz_sightings.csv")) {
        for (const auto& c : s.corners_px)
          if (!c.allFinite()) oracleFailed("a sighting with a non-finite corner");
        if (s.tag_id < 0) oracleFailed("a sighting with a negative tag id");
        auto [it, first] = last.emplace(s.camera, s.stamp_ns);
        if (!first && s.stamp_ns < it->second) oracleFailed("sighting stamps decrease");
        it->second = s.stamp_ns;
      }
    } else if (kind == 1) {
      std::vector<std::string> names;
      std::vector<std::vector<double>> values;
      const auto poses = parsePosesCsv(text, "fuzz_poses.csv", &names, &values);
      if (values.size() != poses.size()) oracleFailed("one row of extra values per pose expected");
      for (std::size_t i = 0; i < poses.size(); ++i) {
        if (!poses[i].pose.matrix().allFinite()) oracleFailed("a non-finite pose");
        if (std::abs(poses[i].pose.linear().determinant() - 1.0) > 1e-9)
          oracleFailed("a pose whose rotation is not normalized");
        if (i > 0 && poses[i].stamp_ns <= poses[i - 1].stamp_ns)
          oracleFailed("pose stamps not strictly increasing");
        if (values[i].size() != names.size()) oracleFailed("extra values do not match the header");
      }
    } else {
      for (const FrameRecord& f : parseFramesCsv(text, "fuzz_frames.csv"))
        if (f.path.empty() || f.camera.empty()) oracleFailed("a frame without camera or path");
    }
  } catch (const InputError&) {
    return Outcome::kRejected;
  }
  return Outcome::kAccepted;
}

}  // namespace fuzz
}  // namespace visualloc
