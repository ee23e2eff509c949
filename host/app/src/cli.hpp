// cli — argument helpers the subcommands share (their messages name the command and the flag).
#pragma once

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cathlab::app {

// argv[i + 1] for the flag argv[i], advancing i; throws "CMD: FLAG needs a value"
inline const char* cli_value(const char* cmd, int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw std::invalid_argument(std::string(cmd) + ": " + argv[i] + " needs a value");
  return argv[++i];
}

// a whole, finite number; throws "CMD: FLAG: 'V' is not a number"
inline double cli_number(const char* cmd, const std::string& flag, const char* v) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (*v == '\0' || *end != '\0' || !(x == x) || x - x != 0.0)
    throw std::invalid_argument(std::string(cmd) + ": " + flag + ": '" + v + "' is not a number");
  return x;
}

// the text of a file, or of standard input for "-"; throws "CMD: FLAG: cannot open PATH"
inline std::string cli_read_text(const char* cmd, const std::string& flag, const std::string& path) {
  std::stringstream ss;
  if (path == "-") {
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(std::string(cmd) + ": " + flag + ": cannot open " + path);
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace cathlab::app
