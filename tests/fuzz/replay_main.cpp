// replay_main — runs a fuzz target's entry point over files (its committed corpus, regression
// inputs of past crashes) without libFuzzer, so the normal and the sanitizer test builds keep
// every input that ever found a bug. Arguments: files or directories (all files inside).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {
int run_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", p.c_str());
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // a copy of exactly the file's size, so ASan sees reads past the end
  std::vector<std::uint8_t> exact(bytes.begin(), bytes.end());
  LLVMFuzzerTestOneInput(exact.data(), exact.size());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  int files = 0, bad = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path arg(argv[i]);
    if (std::filesystem::is_directory(arg)) {
      std::vector<std::filesystem::path> all;
      for (const auto& e : std::filesystem::recursive_directory_iterator(arg))
        if (e.is_regular_file()) all.push_back(e.path());
      std::sort(all.begin(), all.end());
      for (const auto& p : all) { bad += run_file(p); ++files; }
    } else {
      bad += run_file(arg);
      ++files;
    }
  }
  std::printf("replay: %d inputs, %d unreadable\n", files, bad);
  // an empty corpus means the path is wrong, not that all is well
  return (files == 0 || bad != 0) ? 1 : 0;
}
