// png — write and read 8-bit RGBA PNG files (libpng simplified API).
#pragma once

#include <string>

#include "cathlab/render/image.hpp"

namespace cathlab::render_io {

// throws std::runtime_error naming the path on failure
void write_png(const std::string& path, const render::Image& img);
render::Image read_png(const std::string& path);

}  // namespace cathlab::render_io
