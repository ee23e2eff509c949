// rss — resident set size from /proc (Linux), and percentiles of a sample.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cathlab/soak/app_soak.hpp"

namespace cathlab::soak {

double rss_mb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1.0;
  char line[256];
  double kb = -1.0;
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, "VmRSS:", 6) == 0) {
      kb = std::atof(line + 6);
      break;
    }
  }
  std::fclose(f);
  return kb < 0 ? -1.0 : kb / 1024.0;
}

}  // namespace cathlab::soak
