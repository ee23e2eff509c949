// import — centreline polylines (from a .vtp) to vessel definitions in metres.
#pragma once

#include <string>
#include <vector>

#include "cathlab/vessel/tree.hpp"
#include "cathlab/vesselio/vtp.hpp"

namespace cathlab::vesselio {

struct ImportOptions {
  double unit_m = 0;            // metres per file unit; must be declared (VMR files are in cm: 0.01)
  std::string name = "vessel";  // vessel name; with several cells: name_<cell>
  std::vector<int> cells;       // cells to take (empty: all)
  double resample_m = 0;        // > 0: resample each line at this arc-length spacing [m]
  std::string parent;           // parent of the first imported vessel (empty: a root)
};

// one VesselDef per chosen cell; later cells get as parent the first earlier imported vessel
// whose tube holds their first point (VMTK lines share the inlet, branch-split ones touch)
std::vector<vessel::VesselDef> to_vessels(const VtpCentrelines& c, const ImportOptions& opt,
                                          const std::string& where = "import");

}  // namespace cathlab::vesselio
