// A libFuzzer target: compiled once per entry with VISUALLOC_FUZZ_ENTRY set
// to the entry function (fuzz_entries.h). An escaping exception aborts the
// run, which libFuzzer reports as a crash with the input saved.
#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  visualloc::fuzz::VISUALLOC_FUZZ_ENTRY(data, size);
  return 0;
}
