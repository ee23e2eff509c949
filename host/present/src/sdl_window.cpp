// sdl_window — the window module: one SDL window, a streaming RGBA texture, keys to actions.
// Built as libcathlab_window.so and opened by the Presenter on first use (backend.hpp).
#include <SDL.h>

#include <stdexcept>

#include "backend.hpp"
#include "keys.hpp"

namespace cathlab::present {
namespace {

class SdlWindow final : public Backend {
 public:
  SdlWindow(const std::string& title, int width, int height) {
    if (SDL_InitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS) != 0) {
      throw std::runtime_error(std::string("present: SDL video init failed: ") + SDL_GetError());
    }
    window_ = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, 0);
    if (window_ == nullptr) {
      const std::string err = SDL_GetError();
      SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
      throw std::runtime_error("present: cannot open window: " + err);
    }
    // software renderer: works on every driver including dummy, and a 1024^2 blit is cheap
    renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_SOFTWARE);
    if (renderer_ == nullptr) {
      const std::string err = SDL_GetError();
      SDL_DestroyWindow(window_);
      SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
      throw std::runtime_error("present: cannot create renderer: " + err);
    }
  }
  ~SdlWindow() override {
    if (texture_ != nullptr) SDL_DestroyTexture(texture_);
    SDL_DestroyRenderer(renderer_);
    SDL_DestroyWindow(window_);
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS);
  }
  SdlWindow(const SdlWindow&) = delete;
  SdlWindow& operator=(const SdlWindow&) = delete;

  void show(const render::Image& img) override {
    if (img.width <= 0 || img.height <= 0 ||
        img.rgba.size() != static_cast<std::size_t>(img.width) * img.height * 4) {
      throw std::invalid_argument("present: image buffer does not match its size");
    }
    if (texture_ == nullptr || tex_w_ != img.width || tex_h_ != img.height) {
      if (texture_ != nullptr) SDL_DestroyTexture(texture_);
      // ABGR8888 on little-endian = bytes R, G, B, A in memory, our layout
      texture_ = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING, img.width,
                                   img.height);
      if (texture_ == nullptr) throw std::runtime_error(std::string("present: texture: ") + SDL_GetError());
      tex_w_ = img.width;
      tex_h_ = img.height;
    }
    SDL_UpdateTexture(texture_, nullptr, img.rgba.data(), img.width * 4);
    SDL_RenderClear(renderer_);
    SDL_RenderCopy(renderer_, texture_, nullptr, nullptr);
    SDL_RenderPresent(renderer_);
    last_ = img;
  }

  render::Image read_back() const override {
    render::Image out;
    int w = 0, h = 0;
    if (SDL_GetRendererOutputSize(renderer_, &w, &h) != 0 || w <= 0 || h <= 0) return last_;
    out.resize(w, h);
    // the software renderer keeps its target after present, so this reads what was shown
    if (SDL_RenderReadPixels(renderer_, nullptr, SDL_PIXELFORMAT_ABGR8888, out.rgba.data(), w * 4) != 0) {
      return last_;
    }
    return out;
  }

  std::vector<Input> poll() override {
    std::vector<Input> out;
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) {
        out.push_back({Action::kQuit, true});
      } else if (e.type == SDL_KEYDOWN || e.type == SDL_KEYUP) {
        const KeyMap* k = find_key(SDL_GetKeyName(e.key.keysym.sym));
        if (k == nullptr) continue;
        const bool down = e.type == SDL_KEYDOWN;
        if (down && e.key.repeat != 0 && k->held) continue;  // held keys: edges only
        if (!down && !k->held) continue;
        out.push_back({k->action, down});
      }
    }
    return out;
  }

  std::string driver() const override {
    const char* d = SDL_GetCurrentVideoDriver();
    return d != nullptr ? d : "";
  }

 private:
  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  SDL_Texture* texture_ = nullptr;
  int tex_w_ = 0, tex_h_ = 0;
  render::Image last_;
};

}  // namespace
}  // namespace cathlab::present

extern "C" __attribute__((visibility("default"))) cathlab::present::Backend* cathlab_window_open(
    const char* title, int width, int height, std::string* error) {
  try {
    return new cathlab::present::SdlWindow(title, width, height);
  } catch (const std::exception& e) {
    *error = e.what();
    return nullptr;
  }
}
