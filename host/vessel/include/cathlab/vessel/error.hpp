// error — the one exception type of the vessel libraries: bad outside input (a scene, a
// centreline file, a vessel definition) is reported with the offending field named in what().
#pragma once

#include <stdexcept>
#include <string>

namespace cathlab::vessel {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace cathlab::vessel
