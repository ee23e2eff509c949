// cathlab — catheter-navigation trainer: simulator, rig tools, benchmarks.
#include <cstdio>
#include <cstring>

#include "command.hpp"

namespace {

void usage() {
  std::printf("usage: cathlab <command> [options]\n\ncommands:\n");
  for (const auto* c = cathlab::app::commands(); c->name != nullptr; ++c) {
    std::printf("  %-16s %s\n", c->name, c->summary);
  }
  std::printf("\n'cathlab <command> --help' for a command's options\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto* c = cathlab::app::commands(); c->name != nullptr; ++c) {
    if (std::strcmp(argv[1], c->name) == 0) return c->run(argc - 2, argv + 2);
  }
  std::fprintf(stderr, "cathlab: unknown command '%s'\n\n", argv[1]);
  usage();
  return 2;
}
