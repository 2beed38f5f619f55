// Replays every committed fuzz case through the entry the fuzzer ran it
// with: test/fuzz_regressions/<target>/<case> for each target of
// fuzz_entries.h. A case passes when the entry returns (the input was read
// or rejected with InputError); an escaping exception, a crash or (in the
// sanitizer build) a sanitizer report fails it. fuzz_entries_test checks the
// entries themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_entries.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace fuzz {
namespace {

namespace fs = std::filesystem;

const std::string kRegressions = std::string(VISUALLOC_REPO_ROOT) + "/test/fuzz_regressions";

Outcome run(const std::string& name, const std::string& bytes) { return runEntry(name, bytes); }

TEST(FuzzRegression, EveryCommittedCaseReplaysWithoutABug) {
  if (!fs::is_directory(kRegressions)) GTEST_SKIP() << "no folder " << kRegressions;
  int cases = 0;
  for (const auto& dir : fs::directory_iterator(kRegressions)) {
    if (!dir.is_directory()) continue;  // README.md
    const std::string target = dir.path().filename().string();
    ASSERT_NE(findEntry(target), nullptr) << "folder " << dir.path() << " names no fuzz target";
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(dir.path()))
      if (f.is_regular_file()) files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      SCOPED_TRACE(f.string());
      EXPECT_NO_THROW(run(target, readWholeFile(f.string())));
      ++cases;
    }
  }
  if (cases == 0) GTEST_SKIP() << "no committed fuzz case in " << kRegressions;
}

}  // namespace
}  // namespace fuzz
}  // namespace visualloc
