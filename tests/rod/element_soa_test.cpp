// the packed element kernels (element_soa.hpp, every ISA this CPU runs) against the scalar
// reference element_eval, through the public assemble / energy_at: energy, strains, gradient
// and Hessian blocks on random curved rods of every length mod 4 and 8 (the tail lanes), at
// small angles (the packed series), large ones (the per-lane closed forms) and with one element
// near pi (logmap's axis branch); non-finite input still reported.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "cathlab/rod/assemble.hpp"
#include "scenes.hpp"

namespace cathlab::rod {
namespace {

struct Snapshot {
  double energy, energy_only;
  std::vector<Vec6> grad, strain;
  std::vector<double> elem_energy;
  std::vector<Mat6> diag, off;
};

Snapshot run(const RodModel& m, RodData& d, const char* kernel) {
  EXPECT_TRUE(set_element_kernel(kernel)) << kernel;
  Snapshot s;
  s.energy = assemble(m, d, 1.0, true);
  s.energy_only = energy_at(m, d, 1.0, d.pos, d.rot, d.spin);
  s.grad = d.grad;
  s.strain = d.strain;
  s.elem_energy = d.elem_energy;
  s.diag = d.hess.diag;
  s.off = d.hess.off;
  return s;
}

// a random curved rod of n elements, deformed by node rotations up to `rot` [rad] and
// position noise of 1 % of an element; stiffness ratio EA l^2 / EI ~ 1e3 so both parts matter
void random_rod(int n, Variant v, double rot, std::mt19937& rng, RodModel& m, RodData& d) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> q(n + 1);
  Vec3 dir(1, 0, 0);
  q[0] = Vec3(u(rng), u(rng), u(rng));
  for (int i = 1; i <= n; ++i) {
    dir = (expmap(0.2 * Vec3(u(rng), u(rng), u(rng))) * dir).normalized();
    q[i] = q[i - 1] + 0.05 * (1.0 + 0.3 * u(rng)) * dir;
  }
  std::vector<Section> secs;
  for (int i = 0; i < n; ++i) secs.push_back(test::section_for(1.0 + 0.5 * u(rng), 0.05 * n, 1e3 * n * n));
  ASSERT_EQ(build_model(m, q, secs, v), "");
  make_data(m, d);
  for (int i = 0; i <= n; ++i) {
    d.rot[i] = expmap(rot * Vec3(u(rng), u(rng), u(rng)));
    d.pos[i] += 5e-4 * Vec3(u(rng), u(rng), u(rng));
  }
}

// |a - b| <= tol * scale entry by entry, the scale being the largest |entry| of the same kind
// over the rod: force / torque for vectors, the 3x3 quadrant (position-position, position-
// rotation, rotation-rotation) for matrices. Rounding errors are eps times the terms summed, and
// an entry can be small by cancellation (the geometric stiffness against the material one:
// rotation diagonals of either sign in these random states), so its own size is no scale; the
// terms are of the size of the largest entries of their kind (lever arms times stiffnesses).
void expect_close(const Snapshot& ref, const Snapshot& got, int lo, int hi, double tol, const std::string& what) {
  EXPECT_NEAR(got.energy, ref.energy, tol * std::abs(ref.energy)) << what;
  EXPECT_NEAR(got.energy_only, ref.energy_only, tol * std::abs(ref.energy_only)) << what;
  double gs[2] = {0, 0}, ss[2] = {0, 0}, hs[2][2] = {{0, 0}, {0, 0}};
  for (int i = lo; i <= hi; ++i)
    for (int r = 0; r < 6; ++r) {
      gs[r / 3] = std::max(gs[r / 3], std::abs(ref.grad[i][r]));
      if (i < hi) ss[r / 3] = std::max(ss[r / 3], std::abs(ref.strain[i][r]));
      for (int c = 0; c < 6; ++c) {
        hs[r / 3][c / 3] = std::max(hs[r / 3][c / 3], std::abs(ref.diag[i](r, c)));
        if (i < hi) hs[r / 3][c / 3] = std::max(hs[r / 3][c / 3], std::abs(ref.off[i](r, c)));
      }
    }
  double worst_g = 0, worst_h = 0, worst_s = 0;
  for (int i = lo; i <= hi; ++i) {
    for (int c = 0; c < 6; ++c) worst_g = std::max(worst_g, std::abs(got.grad[i][c] - ref.grad[i][c]) / gs[c / 3]);
    if (i < hi) {
      for (int c = 0; c < 6; ++c) worst_s = std::max(worst_s, std::abs(got.strain[i][c] - ref.strain[i][c]) / ss[c / 3]);
      EXPECT_NEAR(got.elem_energy[i], ref.elem_energy[i], tol * std::abs(ref.energy)) << what;
    }
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        const double sc = hs[r / 3][c / 3];
        worst_h = std::max(worst_h, std::abs(got.diag[i](r, c) - ref.diag[i](r, c)) / sc);
        if (i < hi) worst_h = std::max(worst_h, std::abs(got.off[i](r, c) - ref.off[i](r, c)) / sc);
      }
  }
  EXPECT_LT(worst_g, tol) << what;
  EXPECT_LT(worst_s, tol) << what;
  EXPECT_LT(worst_h, tol) << what;
}

class Packed : public ::testing::TestWithParam<Variant> {
 protected:
  void TearDown() override { set_element_kernel(default_kernel_.c_str()); }
  // a random rod of n elements at small angles (the packed series in every lane)
  static void small_angle_rod(int n, unsigned seed, RodModel& m, RodData& d) {
    std::mt19937 rng(seed);
    random_rod(n, GetParam(), 0.05, rng, m, d);
  }
  std::string default_kernel_ = element_kernel();
};

TEST_P(Packed, MatchesScalarKernelEveryIsaLengthAndAngleRange) {
  const Variant v = GetParam();
  std::mt19937 rng(17);
  int compared = 0;
  for (const double rot : {0.01, 0.08, 0.5}) {  // series in every lane / mixed / closed forms
    for (int n = 1; n <= 19; ++n) {
      RodModel m;
      RodData d;
      random_rod(n, v, rot, rng, m, d);
      d.first = (n > 2 && n % 3 == 0) ? 1 : 0;  // an inactive node shifts the lane blocks
      const Snapshot ref = run(m, d, "scalar");
      for (const char* k : {"sse2", "avx2", "avx512"}) {
        if (!set_element_kernel(k)) continue;  // this CPU lacks it
        const Snapshot got = run(m, d, k);
        // every quantity is a few hundred operations on O(1)-conditioned 3x3 algebra: 1e-12
        // is ~5000 eps, far below an error in any term (O(1) relative, cf. element_test)
        expect_close(ref, got, d.first, n, 1e-12,
                     std::string(variant_name(v)) + " " + k + " n=" + std::to_string(n) + " rot=" + std::to_string(rot));
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 3 * 19);  // at least the base-ISA kernel ran everywhere
}

// the packed kernels read a field-major copy of the element constants (model.hpp, elem_cst):
// an element replaced through set_element (nav's cut insertion element: shorter, stiffer) is
// seen by every kernel alike, and a bypassed copy is detected
TEST_P(Packed, ReplacedElementIsSeenByEveryKernel) {
  const Variant v = GetParam();
  RodModel m;
  RodData d;
  small_angle_rod(13, 23, m, d);
  ASSERT_TRUE(element_constants_match(m, 0, m.nelem()));
  const Snapshot before = run(m, d, "scalar");
  for (const int e : {0, 5, 12}) {  // a block's first lane, one inside, the tail
    ElementProps p = m.elem[e];
    p.length *= 0.6;
    p.k = element_stiffness(v, p.length, p.ea, p.ei, p.gj);
    set_element(m, e, p);
  }
  EXPECT_TRUE(element_constants_match(m, 0, m.nelem()));
  const Snapshot ref = run(m, d, "scalar");
  EXPECT_GT(std::abs(ref.energy - before.energy), 0.1 * std::abs(before.energy));  // the change matters
  for (const char* k : {"sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    expect_close(ref, run(m, d, k), 0, 13, 1e-12, std::string(variant_name(v)) + " replaced, " + k);
  }
  RodModel bypassed = m;
  bypassed.elem[7].length *= 2.0;  // not through set_element
  EXPECT_FALSE(element_constants_match(bypassed, 0, bypassed.nelem()));
  EXPECT_TRUE(element_constants_match(bypassed, 0, 7));
  // a model without the packed copy (not made by build_model) takes the scalar kernel
  RodModel unpacked = m;
  unpacked.elem_cst.clear();
  unpacked.elem_cst_stride = 0;
  for (const char* k : {"sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    expect_close(ref, run(unpacked, d, k), 0, 13, 1e-300, std::string(variant_name(v)) + " unpacked, " + k);  // the same kernel: identical
  }
}

TEST_P(Packed, ElementNearPiTakesTheAxisBranch) {
  const Variant v = GetParam();
  RodModel m;
  RodData d;
  small_angle_rod(9, 5, m, d);
  // relative rotation of element 5 of ~3.05 rad (logmap's near-pi branch, t >= 3)
  d.rot[6] = expmap(3.05 * Vec3(0.36, 0.48, 0.8)) * d.rot[5];
  const Snapshot ref = run(m, d, "scalar");
  for (const char* k : {"sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    expect_close(ref, run(m, d, k), 0, 9, 1e-12, std::string(variant_name(v)) + " " + k);
  }
}

TEST_P(Packed, NonFiniteInputIsReported) {
  const Variant v = GetParam();
  std::mt19937 rng(8);
  for (const char* k : {"sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    for (const int node : {0, 4, 7}) {  // first lane, a later block, the tail
      RodModel m;
      RodData d;
      random_rod(7, v, 0.1, rng, m, d);
      d.pos[node].y() = std::numeric_limits<double>::quiet_NaN();
      EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k << " node " << node;
      EXPECT_EQ(energy_at(m, d, 1.0, d.pos, d.rot, d.spin), std::numeric_limits<double>::infinity()) << k;
      random_rod(7, v, 0.1, rng, m, d);
      d.rot[node](2, 1) = std::numeric_limits<double>::infinity();
      EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k << " node " << node;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, Packed, ::testing::Values(Variant::paper, Variant::midpoint),
                         [](const auto& v) { return std::string(variant_name(v.param)); });

TEST(PackedSelect, UnknownOrUnavailableKernelRefused) {
  const std::string before = element_kernel();
  EXPECT_FALSE(set_element_kernel("avx1024"));
  EXPECT_EQ(before, element_kernel());
  EXPECT_TRUE(set_element_kernel("scalar"));
  EXPECT_STREQ(element_kernel(), "scalar");
  EXPECT_TRUE(set_element_kernel(before.c_str()));
}

}  // namespace
}  // namespace cathlab::rod
