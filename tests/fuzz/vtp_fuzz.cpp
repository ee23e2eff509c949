// fuzz target "vtp": bytes of a .vtp file -> centreline polylines (expat, base64, zlib, raw
// appended data, both header widths and byte orders) -> vessel definitions in metres. Bad
// input may only end in vessel::Error. Every polyline has one radius per point, and an import
// that succeeds yields finite coordinates and radii.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "cathlab/vessel/error.hpp"
#include "cathlab/vesselio/import.hpp"
#include "cathlab/vesselio/vtp.hpp"
#include "fuzz_check.hpp"

using namespace cathlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vesselio::VtpCentrelines c;
  try {
    c = vesselio::parse_vtp(bytes, "MaximumInscribedSphereRadius", "fuzz");
  } catch (const vessel::Error&) {
    return 0;
  }
  for (const auto& l : c.lines) FUZZ_CHECK(l.points.size() == l.radii.size());
  vesselio::ImportOptions opt;
  opt.unit_m = 0.01;
  try {
    const auto defs = vesselio::to_vessels(c, opt, "fuzz");
    for (const auto& d : defs) {
      for (const auto& p : d.points_m) FUZZ_CHECK(p.allFinite());
      for (double r : d.radii_m) FUZZ_CHECK(std::isfinite(r));
    }
  } catch (const vessel::Error&) {
  }
  return 0;
}
