// The survey's anchors file: a map.yaml whose tags may carry sigma_m and
// sigma_deg (include/visualloc/survey/tag_survey.h).
#include <cmath>

#include "io/tag_map_yaml.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {

std::vector<SurveyAnchor> parseSurveyAnchors(const std::string& yaml_text, const std::string& source_name,
                                             double default_sigma_m, double default_sigma_deg, TagMap* as_map) {
  std::vector<double> sigma_m, sigma_deg;
  const TagMap map = io_internal::parseTagMapWithExtraKeys(
      yaml_text, source_name, {"sigma_m", "sigma_deg"},
      [&](std::size_t i, const io_internal::YamlMapping& keys) {
        sigma_m.resize(i + 1, default_sigma_m);
        sigma_deg.resize(i + 1, default_sigma_deg);
        if (keys.has("sigma_m")) sigma_m[i] = keys.get("sigma_m").asPositiveDouble();
        if (keys.has("sigma_deg")) sigma_deg[i] = keys.get("sigma_deg").asPositiveDouble();
      });
  if (map.size() == 0) throw InputError(source_name, 1, "tags", "an anchors file needs at least one tag");
  std::vector<SurveyAnchor> anchors;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const MapTag& t = map.tags()[i];
    SurveyAnchor a;
    a.family = t.family;
    a.id = t.id;
    a.size_m = t.size_m;
    a.T_map_tag = t.T_map_tag;
    a.sigma_m = sigma_m[i];
    a.sigma_rad = sigma_deg[i] * M_PI / 180.0;
    anchors.push_back(a);
  }
  if (as_map) *as_map = map;
  return anchors;
}

std::vector<SurveyAnchor> loadSurveyAnchors(const std::string& path, double default_sigma_m,
                                            double default_sigma_deg, TagMap* as_map) {
  return parseSurveyAnchors(readWholeFile(path), path, default_sigma_m, default_sigma_deg, as_map);
}

}  // namespace visualloc
