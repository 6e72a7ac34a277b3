// fuzz/fuzz_urdf.cpp: the libFuzzer entry point of the urdf target (fuzz/harnesses.hpp).
#include "fuzz/urdf_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return proxima::fuzz::urdf(data, size);
}
