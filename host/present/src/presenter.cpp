// presenter — one SDL window, a streaming RGBA texture, keyboard to actions (see header).
#include "cathlab/present/presenter.hpp"

#include <SDL.h>

#include <cstring>
#include <stdexcept>

namespace cathlab::present {

namespace {

struct KeyMap {
  const char* name;
  Action action;
  bool held;  // reports key-up too
};

constexpr KeyMap kKeys[] = {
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

const KeyMap* find(const char* name) {
  for (const KeyMap& k : kKeys) {
    if (std::strcmp(k.name, name) == 0) return &k;
  }
  return nullptr;
}

}  // namespace

bool map_key(const std::string& name, Action& out) {
  const KeyMap* k = find(name.c_str());
  if (k == nullptr) return false;
  out = k->action;
  return true;
}

struct Presenter::Impl {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  int tex_w = 0, tex_h = 0;
  render::Image last;
};

Presenter::Presenter(const std::string& title, int width, int height) : impl_(std::make_unique<Impl>()) {
  if (SDL_InitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS) != 0) {
    throw std::runtime_error(std::string("present: SDL video init failed: ") + SDL_GetError());
  }
  impl_->window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, 0);
  if (impl_->window == nullptr) {
    const std::string err = SDL_GetError();
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
    throw std::runtime_error("present: cannot open window: " + err);
  }
  // software renderer: works on every driver including dummy, and a 1024^2 blit is cheap
  impl_->renderer = SDL_CreateRenderer(impl_->window, -1, SDL_RENDERER_SOFTWARE);
  if (impl_->renderer == nullptr) {
    const std::string err = SDL_GetError();
    SDL_DestroyWindow(impl_->window);
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
    throw std::runtime_error("present: cannot create renderer: " + err);
  }
}

Presenter::~Presenter() {
  if (impl_->texture != nullptr) SDL_DestroyTexture(impl_->texture);
  SDL_DestroyRenderer(impl_->renderer);
  SDL_DestroyWindow(impl_->window);
  SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
}

void Presenter::show(const render::Image& img) {
  if (img.width <= 0 || img.height <= 0 || img.rgba.size() != static_cast<std::size_t>(img.width) * img.height * 4) {
    throw std::invalid_argument("present: image buffer does not match its size");
  }
  if (impl_->texture == nullptr || impl_->tex_w != img.width || impl_->tex_h != img.height) {
    if (impl_->texture != nullptr) SDL_DestroyTexture(impl_->texture);
    // ABGR8888 on little-endian = bytes R, G, B, A in memory, our layout
    impl_->texture = SDL_CreateTexture(impl_->renderer, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING,
                                       img.width, img.height);
    if (impl_->texture == nullptr) throw std::runtime_error(std::string("present: texture: ") + SDL_GetError());
    impl_->tex_w = img.width;
    impl_->tex_h = img.height;
  }
  SDL_UpdateTexture(impl_->texture, nullptr, img.rgba.data(), img.width * 4);
  SDL_RenderClear(impl_->renderer);
  SDL_RenderCopy(impl_->renderer, impl_->texture, nullptr, nullptr);
  SDL_RenderPresent(impl_->renderer);
  impl_->last = img;
}

render::Image Presenter::read_back() const {
  render::Image out;
  int w = 0, h = 0;
  if (SDL_GetRendererOutputSize(impl_->renderer, &w, &h) != 0 || w <= 0 || h <= 0) return impl_->last;
  out.resize(w, h);
  // the software renderer keeps its target after present, so this reads what was shown
  if (SDL_RenderReadPixels(impl_->renderer, nullptr, SDL_PIXELFORMAT_ABGR8888, out.rgba.data(), w * 4) != 0) {
    return impl_->last;
  }
  return out;
}

std::vector<Input> Presenter::poll() {
  std::vector<Input> out;
  SDL_Event e;
  while (SDL_PollEvent(&e)) {
    if (e.type == SDL_QUIT) {
      out.push_back({Action::kQuit, true});
    } else if (e.type == SDL_KEYDOWN || e.type == SDL_KEYUP) {
      const KeyMap* k = find(SDL_GetKeyName(e.key.keysym.sym));
      if (k == nullptr) continue;
      const bool down = e.type == SDL_KEYDOWN;
      if (down && e.key.repeat != 0 && k->held) continue;  // held keys: edges only
      if (!down && !k->held) continue;
      out.push_back({k->action, down});
    }
  }
  return out;
}

std::string Presenter::driver() const {
  const char* d = SDL_GetCurrentVideoDriver();
  return d != nullptr ? d : "";
}

}  // namespace cathlab::present
