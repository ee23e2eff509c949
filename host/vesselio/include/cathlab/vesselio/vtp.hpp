// vtp — VTK XML PolyData centrelines (VMTK output): polylines with a per-point radius array.
//
// Reads <Points>, <Lines> (connectivity + offsets) and one <PointData> array (by default VMTK's
// MaximumInscribedSphereRadius), in any of VTK's encodings: ascii, inline binary (base64), and
// <AppendedData> as base64 or raw; uncompressed or vtkZLibDataCompressor blocks; UInt32 or
// UInt64 headers; little or big endian. XML goes through expat, inflation through zlib.
// Values stay in the file's units; import.hpp converts to metres with a declared unit.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace cathlab::vesselio {

struct Polyline {
  std::vector<Eigen::Vector3d> points;  // in file units
  std::vector<double> radii;            // in file units
};

struct VtpCentrelines {
  std::vector<Polyline> lines;            // one per line cell, in file order
  std::vector<std::string> point_arrays;  // names of all point-data arrays found
};

// parse a whole file's bytes; throws vessel::Error "<source>: ..." naming the element, array or
// XML line that is wrong
VtpCentrelines parse_vtp(std::string_view bytes, const std::string& radius_array = "MaximumInscribedSphereRadius",
                         const std::string& source = "vtp");
VtpCentrelines read_vtp(const std::filesystem::path& path,
                        const std::string& radius_array = "MaximumInscribedSphereRadius");

}  // namespace cathlab::vesselio
