// backend — what the window module (libcathlab_window.so, the only code that links SDL) gives a
// Presenter: the module is opened with dlopen when the first window is made, so no subcommand
// without a window loads SDL, PulseAudio or X11.
#pragma once

#include <string>
#include <vector>

#include "cathlab/present/presenter.hpp"

namespace cathlab::present {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual void show(const render::Image& img) = 0;
  virtual std::vector<Input> poll() = 0;
  virtual std::string driver() const = 0;
  virtual render::Image read_back() const = 0;
};

// the module's one entry point: a window, or nullptr with the reason in *error
using OpenWindowFn = Backend* (*)(const char* title, int width, int height, std::string* error);
constexpr const char* kOpenWindowSymbol = "cathlab_window_open";

}  // namespace cathlab::present
