// fuzz/fuzz_gmm_json.cpp: the libFuzzer entry point of the gmm_json target (fuzz/harnesses.hpp).
#include "fuzz/harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return proxima::fuzz::gmm_json(data, size);
}
