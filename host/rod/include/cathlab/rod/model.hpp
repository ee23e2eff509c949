// model — the constant part of a rod (MuJoCo's mjModel): reference curve, per-element
// cross-section and material, the element stiffness of the chosen strain variant.
//
// Design note (paper Sec. 4). Nodes i = 0..n carry a position p_i and a deformation rotation
// M_i (identity in the reference state). Element e joins nodes e and e+1; its reference chord is
// q_{e+1} - q_e = l_e R_e e_x, where R_e is the element's reference frame (x along the chord,
// y/z parallel-transported from the previous element so a curved reference has no spurious roll).
// Strains are measured in the element's material frames A = M_e R_e, B = M_{e+1} R_e:
//   u = A^T (p_{e+1} - p_e),  R = A^T B
//   paper    (eqs. 13-14 as written): y = u - l e_x, w = vee(skew(R - I)) (= sin of the angle)
//   leftlog  : y = u - l e_x,            w = log(R)       (same left-node frame, exact angle)
//   midpoint : y = exp(-log(R)/2) u - l e_x, w = log(R)   (strain in the mid-rotation frame)
// and E_e = 1/2 s^T K_e s (eq. 15). For paper and leftlog K_e is eq. 16 (the cantilever stiffness
// of a straight Euler-Bernoulli element, tip relative to the left node); in the midpoint frame the
// same beam decouples (y_mid = y_left - (w/2) x l e_x to first order) into
// K_mid = diag(EA/l, 12EI/l^3, 12EI/l^3, GJ/l, EI/l, EI/l), which is what midpoint uses.
#pragma once

#include <string>
#include <vector>

#include "cathlab/rod/rotation.hpp"

namespace cathlab::rod {

enum class Variant { paper, leftlog, midpoint };

// "paper" / "leftlog" / "midpoint"; false for an unknown name
bool parse_variant(const std::string& name, Variant& out);
const char* variant_name(Variant v);

// the most elements one rod may have: its solver memory is ~7 kB per element (a 10^6-element
// problem took 7.4 GB), so this bounds a problem at ~0.7 GB and ~15 ms per Newton iteration
constexpr int kMaxElements = 100000;

// cross-section and material of one element (SI)
struct Section {
  double outer_diameter = 2e-3;  // [m]
  double inner_diameter = 0.0;   // [m] 0 for a solid rod
  double youngs_modulus = 1e9;   // [Pa]
  double shear_modulus = 0.4e9;  // [Pa]
  double density = 1100.0;       // [kg/m^3] for gravity
};

struct ElementProps {
  double length;      // [m] reference chord length l
  double ea;          // [N]
  double ei;          // [N m^2]
  double gj;          // [N m^2]
  double radius;      // [m] outer radius (handed to the external potential)
  double mass_per_m;  // [kg/m]
  Mat3 frame;         // R_e: reference frame, column 0 along the chord
  Mat6 k;             // K_e in the element frame for the model's variant (element_stiffness()).
                      // The kernels read only its pattern: symmetric, diagonal 3x3 blocks, and
                      // the couplings (1,5) and (2,4); any other entry is taken as zero
};

// the constant rod: built once from reference nodes and sections, then read-only
struct RodModel {
  Variant variant = Variant::midpoint;
  std::vector<Vec3> ref_pos;            // (nnode) q_i [m]
  std::vector<ElementProps> elem;       // (nelem) change through set_element() only
  // the packed kernels' copy of what they read of elem (18 of its 51 doubles), field-major
  // (element_soa.hpp, kCst*): 144 bytes per element streamed instead of 408, and W elements'
  // constant one vector load instead of a gather. Kept in step with elem by build_model() and
  // set_element(); assemble() checks it in builds with assertions.
  std::vector<double> elem_cst;
  int elem_cst_stride = 0;  // nelem rounded up to 8
  double length = 0.0;                  // [m] sum of l_e
  double force_scale = 1.0;             // [N] max EI / L^2, for dimensionless residuals
  double torque_scale = 1.0;            // [N m] max EI / L
  double residual_floor = 0.0;          // [1] round-off level of the residual (eps * max(EA/l) * L / force_scale)

  int nnode() const { return static_cast<int>(ref_pos.size()); }
  int nelem() const { return static_cast<int>(elem.size()); }
};

// builds a model from reference nodes (>= 2, distinct consecutive) and one section per element;
// the first element's y axis is `normal` projected off its chord (any vector not along it).
// Returns an empty string on success, else a message naming the bad input.
std::string build_model(RodModel& out, const std::vector<Vec3>& ref_pos, const std::vector<Section>& sections,
                        Variant variant, const Vec3& normal = Vec3(0.0, 1.0, 0.0));

// replaces element e's properties (and the packed kernels' copy of them); e in 0..nelem-1
void set_element(RodModel& m, int e, const ElementProps& p);
// true if elem_cst holds elements lo..hi-1 of elem (the packed kernels' invariant)
bool element_constants_match(const RodModel& m, int lo, int hi);

// the 6x6 element stiffness in the element frame for a variant (eq. 16 or its midpoint form)
Mat6 element_stiffness(Variant v, double l, double ea, double ei, double gj);

}  // namespace cathlab::rod
