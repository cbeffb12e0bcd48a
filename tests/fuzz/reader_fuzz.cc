// libFuzzer target of one reader (docs/fuzzing.md): LIGHTCAP_FUZZ_CHECK names its check in
// tests/fuzz/reader_contract.h (set per target in tests/fuzz/CMakeLists.txt); a broken contract prints the verdict
// and aborts, so libFuzzer saves the input.
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/reader_contract.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const lightcap::fuzz::Verdict verdict =
      lightcap::fuzz::LIGHTCAP_FUZZ_CHECK(std::string_view(reinterpret_cast<const char*>(data), size));
  FUZZ_CHECK(verdict.empty(), verdict.c_str());
  return 0;
}
