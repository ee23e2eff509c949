// tubes — attenuating tube segments and their splatting onto the detector.
//
// Every radio-dense thing in the image (contrast lumen, catheter, ribs, vertebrae, lungs as a
// negative excess) is a polyline of cylinder segments. Segment k runs from a to b with radius r;
// its end faces are the mitre planes at the joints (normal = bisector of the adjacent segment
// directions), so neighbouring segments share a plane and a ray is never counted twice or missed
// at a bend. The line integral of attenuation along a ray is then
//
//   tau(ray) = sum_k mu_k * |ray ∩ cylinder_k ∩ slab_k|
//
// with the chord of the infinite cylinder found from the ray's distance to the axis (stable in
// float: the discriminant r^2 |v_perp|^2 - (g.v)^2 is formed from small numbers), then clipped by
// the two mitre planes. Rays all start at the source, so w = S - a and g = d x w are per-segment
// constants and a pixel costs a handful of dot products. Each segment touches only the pixels of
// its projected oriented rectangle (axis +- projected radius, ends extended by the mitre and
// end-disc overhang), scanned row by row.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cathlab/render/carm.hpp"

namespace cathlab::render {

struct TubeSegment {
  Eigen::Vector3d a, b;    // axis end points in W [m]
  Eigen::Vector3d n0, n1;  // mitre-plane normals at a and b, both pointing from a towards b
  double radius_m = 0.0;
  double mu_per_m = 0.0;   // linear attenuation (excess over soft tissue) [1/m]
};

// segments of a polyline with per-sample radius (segment radius = mean of its two samples);
// mu is set to `mu_per_m` for all of them
void append_polyline(std::vector<TubeSegment>& out, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<double>& radius_m, double mu_per_m);

// exact chord length [m] of a ray (origin o, any non-zero direction v) through one segment:
// the reference for the splatter (used by tests; double precision)
double chord_length(const TubeSegment& s, const Eigen::Vector3d& o, const Eigen::Vector3d& v);

// adds mu * chord of each segment into tau (width x height floats, row-major) for the rays of
// the C-arm; segments with mu == 0 are skipped. Returns the number of pixels evaluated.
std::int64_t splat(const CArm& carm, const std::vector<TubeSegment>& segments, float* tau);

}  // namespace cathlab::render
