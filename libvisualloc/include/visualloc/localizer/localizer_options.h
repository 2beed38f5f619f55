// The one check of LocalizerOptions: every range, named by its key as in
// config/visualloc.yaml ("ekf/gate_chi2", "guided_detection/max_sigma_m", ...).
// The node (its rosparams), `visualloc localize` and the localizers all call it.
#pragma once

#include <string>
#include <vector>

#include "visualloc/localizer/localizer.h"

namespace visualloc {

// Every problem, one per entry: "<key>: must be > 0 (got -1)". Empty when usable.
std::vector<std::string> localizerOptionProblems(const LocalizerOptions& options);

// Throws InputError listing localizerOptionProblems, one per line, if any.
void validateLocalizerOptions(const LocalizerOptions& options);

// Reads LocalizerOptions from a YAML file laid out as config/visualloc.yaml
// (the file the node loads as its parameters): keys absent keep their
// defaults. The node's own keys (frames, topics, rates, files; listed in
// localizer_options.cc) are accepted and not used. An unknown key, a wrong
// type or a value validateLocalizerOptions refuses throws InputError naming
// the file, the line and the key.
LocalizerOptions loadLocalizerOptions(const std::string& path);
LocalizerOptions parseLocalizerOptions(const std::string& yaml_text, const std::string& source_name);

}  // namespace visualloc
