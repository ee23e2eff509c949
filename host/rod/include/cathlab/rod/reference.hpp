// reference — reference curves made of straight pieces, circular arcs and polylines, cut into
// straight elements (chords) with one cross-section per segment.
#pragma once

#include <string>
#include <vector>

#include "cathlab/rod/model.hpp"

namespace cathlab::rod {

struct Segment {
  enum class Kind { straight, arc, polyline };
  Kind kind = Kind::straight;
  double length = 0.0;           // [m] straight
  double radius = 0.0;           // [m] arc
  double angle = 0.0;            // [rad] arc, turning the tangent about `axis`
  Vec3 axis = Vec3(0, 0, 1);     // arc: rotation axis (its part along the tangent is dropped)
  std::vector<Vec3> points;      // [m] polyline: world points visited after the current end
  int elements = 0;              // 0: share of the total by length
  Section section;
};

struct ReferenceSpec {
  Vec3 origin = Vec3::Zero();       // [m] node 0 (the insertion / clamp)
  Vec3 tangent = Vec3(1, 0, 0);     // initial direction
  std::vector<Segment> segments;
};

// nodes and per-element sections; total_elements > 0 distributes that many by length
// (at least one per straight piece), else each segment's `elements` is used.
// Returns "" or a message naming the bad field.
std::string build_reference(const ReferenceSpec& spec, int total_elements, std::vector<Vec3>& nodes,
                            std::vector<Section>& sections);

}  // namespace cathlab::rod
