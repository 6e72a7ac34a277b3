// fuzz/fuzz_proxy_json.cpp: the libFuzzer entry point of the proxy_json target (fuzz/harnesses.hpp).
#include "fuzz/harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return proxima::fuzz::proxy_json(data, size);
}
