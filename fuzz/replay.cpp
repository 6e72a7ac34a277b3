// fuzz/replay.cpp: runs a fuzz target's harness on files, without libFuzzer: the seed corpora and the
// inputs that once broke a reader (fuzz/regressions/<target>/) are replayed by the test suite with the
// compiler and sanitizers of each build (tests: fuzz.replay.<target>).
//
//   fuzz_replay <target> <file or folder>...
//
// Every file of each folder (sorted by name) goes through the target's harness (fuzz/harnesses.hpp),
// which aborts on a broken promise. Exit code 0 after all of them, 2 for bad arguments or no input.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/harnesses.hpp"
#ifdef PROXIMA_FUZZ_WITH_URDF
#include "fuzz/urdf_harness.hpp"
#endif

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using Harness = int (*)(const std::uint8_t*, std::size_t);
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_replay <target> <file or folder>...\n");
    return 2;
  }
  const std::string target = argv[1];
  Harness harness = nullptr;
  if (target == "gmm_json") harness = proxima::fuzz::gmm_json;
  if (target == "proxy_json") harness = proxima::fuzz::proxy_json;
  if (target == "scenario_json") harness = proxima::fuzz::scenario_json;
#ifdef PROXIMA_FUZZ_WITH_URDF
  if (target == "urdf") harness = proxima::fuzz::urdf;
#endif
  if (!harness) {
    std::fprintf(stderr, "fuzz_replay: unknown target '%s'\n", target.c_str());
    return 2;
  }
  std::vector<fs::path> files;
  for (int i = 2; i < argc; ++i) {
    const fs::path p = argv[i];
    if (fs::is_directory(p)) {
      std::vector<fs::path> in;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) in.push_back(e.path());
      std::sort(in.begin(), in.end());
      files.insert(files.end(), in.begin(), in.end());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "fuzz_replay: '%s' is neither a file nor a folder\n", argv[i]);
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "fuzz_replay: no input\n");
    return 2;
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    std::printf("%s: %s (%zu bytes)\n", target.c_str(), f.string().c_str(), bytes.size());
    std::fflush(stdout);
    harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("fuzz_replay %s: %zu inputs, no broken promise\n", target.c_str(), files.size());
  return 0;
}
