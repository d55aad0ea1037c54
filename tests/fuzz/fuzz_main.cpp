// One libFuzzer target; SKYSTOP_FUZZ_HARNESS names the harness (tests/fuzz/harnesses.h).
#include "tests/fuzz/harnesses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  skystop::fuzz::SKYSTOP_FUZZ_HARNESS(data, size);
  return 0;
}
