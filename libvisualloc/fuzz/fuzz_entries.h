// The fuzz entry functions: one per fuzzed input, shared by the libFuzzer
// targets (fuzzer_main.cc, clang, VISUALLOC_FUZZ=ON) and by the gtest that
// replays every committed crash case (fuzz_regression_test.cc, any compiler),
// so that a case replays exactly as the fuzzer ran it.
//
// Contract of every entry: bad input is rejected with visualloc::InputError,
// which the entry catches (Outcome::kRejected). Anything else is a bug and
// escapes: another exception type (also std::logic_error thrown by an
// entry's own oracle, e.g. a parsed map that its writer refuses), a crash, a
// sanitizer report, a leak or a hang.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace visualloc {
namespace fuzz {

enum class Outcome {
  kAccepted,  // the input was read (and passed the entry's oracle)
  kRejected,  // InputError, the expected answer to bad input
  kIgnored,   // not tried (the detector's input is too large to be quick)
};

using EntryFn = Outcome (*)(const std::uint8_t* data, std::size_t size);

// map.yaml text (parseTagMap); an accepted map must round-trip through its writer.
Outcome mapYaml(const std::uint8_t* data, std::size_t size);
// rig.yaml text (parseRig); an accepted rig must round-trip through its writer.
Outcome rigYaml(const std::uint8_t* data, std::size_t size);
// A simulator scenario (parseScenario); `extends` resolves next to the
// built-in scenarios folder.
Outcome scenarioYaml(const std::uint8_t* data, std::size_t size);
// The first byte picks the CSV kind (its value % 3: '0' sightings.csv,
// '1' poses (odometry / groundtruth / estimates, with extra columns),
// '2' frames.csv); the rest is the file's text.
Outcome csvFile(const std::uint8_t* data, std::size_t size);
// TagDetector on an image described by a 16-byte header (detector_entry.cc)
// followed by the pixels: a whole-image and a region-of-interest detection.
Outcome detectorImage(const std::uint8_t* data, std::size_t size);

struct Entry {
  const char* name;  // the fuzzer's name and its folder of regressions / corpus
  EntryFn fn;
};
// Every entry, by name: map_yaml, rig_yaml, scenario_yaml, csv, detector.
const std::vector<Entry>& entries();
// The entry of that name; nullptr if there is none.
EntryFn findEntry(const std::string& name);
// Runs the entry of that name on `bytes` (tests); throws std::invalid_argument
// for an unknown name.
Outcome runEntry(const std::string& name, const std::string& bytes);

// Throws std::logic_error("fuzz oracle: " + what): a bug the sanitizers
// cannot see (an inconsistent answer).
[[noreturn]] void oracleFailed(const std::string& what);

}  // namespace fuzz
}  // namespace visualloc
