// Replays a fuzz target's regression inputs (tests/fuzz/regressions/<target>/) and its seed
// corpus through the target's LLVMFuzzerTestOneInput, in the regular build: each input that once
// crashed a fuzzer stays a test. A target's failed check aborts this process, which fails it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

// Every regular file under the target's folders (FUZZ_INPUT_DIRS, ':'-separated), sorted.
std::vector<fs::path> inputs(const std::string& dirs) {
  std::vector<fs::path> out;
  for (std::size_t b = 0, e; b <= dirs.size(); b = e + 1) {
    e = std::min(dirs.find(':', b), dirs.size());
    const fs::path dir = dirs.substr(b, e - b);
    if (!fs::is_directory(dir)) continue;
    for (const auto& f : fs::recursive_directory_iterator(dir)) {
      if (f.is_regular_file() && f.path().filename() != "README.md") out.push_back(f.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(FuzzReplay, EveryRegressionAndSeedRunsClean) {
  const auto files = inputs(FUZZ_INPUT_DIRS);
  ASSERT_FALSE(files.empty()) << "no inputs in " << FUZZ_INPUT_DIRS;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // What a crash prints first names the input.
    std::fprintf(stderr, "replay %s (%zu bytes)\n", f.c_str(), bytes.size());
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
}

}  // namespace
