// presenter — a window that shows the fluoroscope picture and turns keys into trainer input.
//
// No SDL types leak out of this header: the app sees Input events and an Image. Works with
// SDL_VIDEODRIVER=dummy (no display) for tests and headless runs; the window is then virtual.
//
// Keys: F or Space = fluoro pedal (held), C = contrast (held), R = roadmap on/off,
// arrows = LAO/RAO (left/right) and cranial/caudal (up/down), + / - = zoom in / out,
// PageUp/PageDown = table head/foot, N = next catheter, Backspace = reset, Esc or close = quit,
// W / S = advance / retract the catheter (keyboard stand-in for the rig).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cathlab/render/image.hpp"

namespace cathlab::present {

enum class Action {
  kQuit,
  kFluoroPedal,   // pressed = down
  kContrast,      // pressed = down
  kToggleRoadmap,
  kLao,           // rotate towards LAO (RAO when held with pressed = false is not used)
  kRao,
  kCranial,
  kCaudal,
  kZoomIn,
  kZoomOut,
  kTableHead,
  kTableFoot,
  kNextCatheter,
  kReset,
  kAdvance,       // keyboard stand-in for the rig: push (held)
  kRetract,       // pull (held)
};

struct Input {
  Action action;
  bool pressed = true;  // key down (true) or up (false); toggles and one-shots report presses only
};

// key name (as SDL names it, e.g. "Space", "F", "Left") to action; false if unmapped
bool map_key(const std::string& sdl_key_name, Action& out);

class Presenter {
 public:
  // opens a window of the given size (scales the picture to it); throws std::runtime_error
  Presenter(const std::string& title, int width, int height);
  ~Presenter();
  Presenter(const Presenter&) = delete;
  Presenter& operator=(const Presenter&) = delete;

  void show(const render::Image& img);
  // events since the last call (never blocks)
  std::vector<Input> poll();
  // name of the SDL video driver in use ("x11", "dummy", ...)
  std::string driver() const;
  // the last shown picture as the window holds it (RGBA), for checks without a screen grab
  render::Image read_back() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cathlab::present
