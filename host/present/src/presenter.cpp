// presenter — the Presenter forwards to the window module (backend.hpp), which it opens with
// dlopen on first use: CATHLAB_WINDOW_MODULE if set, else libcathlab_window.so in the build's
// lib/ folder (beside bin/ and tests/), else the dynamic loader's search path.
#include "cathlab/present/presenter.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "backend.hpp"
#include "keys.hpp"

namespace cathlab::present {

namespace {

constexpr const char* kModuleName = "libcathlab_window.so";

// the folder of the running program, "" if unknown
std::string program_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}

OpenWindowFn open_window_fn() {
  static std::once_flag once;
  static OpenWindowFn fn = nullptr;
  static std::string error;
  std::call_once(once, [] {
    std::string tried;
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("CATHLAB_WINDOW_MODULE"); env != nullptr && *env != '\0') {
      candidates.emplace_back(env);
    } else {
      const std::string dir = program_dir();
      if (!dir.empty()) candidates.push_back(dir + "/../lib/" + kModuleName);
      candidates.emplace_back(kModuleName);
    }
    for (const auto& c : candidates) {
      void* h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (h == nullptr) {
        const char* e = ::dlerror();
        tried += "\n  " + c + ": " + (e != nullptr ? e : "cannot open");
        continue;
      }
      fn = reinterpret_cast<OpenWindowFn>(::dlsym(h, kOpenWindowSymbol));
      if (fn != nullptr) return;
      tried += "\n  " + c + ": no symbol " + kOpenWindowSymbol;
    }
    error = "present: the window module (" + std::string(kModuleName) + ", built with cathlab) was not found:" + tried;
  });
  if (fn == nullptr) throw std::runtime_error(error);
  return fn;
}

}  // namespace

bool map_key(const std::string& name, Action& out) {
  const KeyMap* k = find_key(name.c_str());
  if (k == nullptr) return false;
  out = k->action;
  return true;
}

struct Presenter::Impl {
  std::unique_ptr<Backend> window;
};

Presenter::Presenter(const std::string& title, int width, int height) : impl_(std::make_unique<Impl>()) {
  std::string error;
  impl_->window.reset(open_window_fn()(title.c_str(), width, height, &error));
  if (!impl_->window) throw std::runtime_error(error);
}

Presenter::~Presenter() = default;

void Presenter::show(const render::Image& img) { impl_->window->show(img); }
render::Image Presenter::read_back() const { return impl_->window->read_back(); }
std::vector<Input> Presenter::poll() { return impl_->window->poll(); }
std::string Presenter::driver() const { return impl_->window->driver(); }

}  // namespace cathlab::present
