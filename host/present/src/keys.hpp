// keys — the one key table: SDL key names to trainer actions, and which keys are held (report
// key-up too). Compiled into the presenter (map_key) and the window module (poll).
#pragma once

#include <cstring>

#include "cathlab/present/presenter.hpp"

namespace cathlab::present {

struct KeyMap {
  const char* name;
  Action action;
  bool held;  // reports key-up too
};

inline constexpr KeyMap kKeys[] = {
    {"Escape", Action::kQuit, false},        {"Q", Action::kQuit, false},
    {"F", Action::kFluoroPedal, true},       {"Space", Action::kFluoroPedal, true},
    {"C", Action::kContrast, true},          {"R", Action::kToggleRoadmap, false},
    {"Right", Action::kLao, true},           {"Left", Action::kRao, true},
    {"Up", Action::kCranial, true},          {"Down", Action::kCaudal, true},
    {"=", Action::kZoomIn, false},           {"Keypad +", Action::kZoomIn, false},
    {"-", Action::kZoomOut, false},          {"Keypad -", Action::kZoomOut, false},
    {"PageUp", Action::kTableHead, true},    {"PageDown", Action::kTableFoot, true},
    {"N", Action::kNextCatheter, false},     {"Backspace", Action::kReset, false},
    {"W", Action::kAdvance, true},           {"S", Action::kRetract, true},
};

inline const KeyMap* find_key(const char* name) {
  for (const KeyMap& k : kKeys) {
    if (std::strcmp(k.name, name) == 0) return &k;
  }
  return nullptr;
}

}  // namespace cathlab::present
