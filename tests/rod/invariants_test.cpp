// invariants the navigation loop relies on: a sized RodData solves without touching the heap,
// results are bit-for-bit repeatable, and forces are equal and opposite.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>
#include <new>

#include "cathlab/rod/assemble.hpp"
#include "cathlab/rod/solver.hpp"
#include "scenes.hpp"

// counts every heap allocation in this test binary (only read around the calls under test).
// The replaced operators pair malloc with free (tests/rod/CMakeLists.txt turns off GCC's
// mismatched-new-delete check for this file: it sees the replaced delete's free() inlined after
// a new-expression and reports a mismatch that is not one)
static std::atomic<long> g_allocs{0};
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace cathlab::rod {
namespace {

struct Wall : ExternalPotential {  // a soft floor under the rod
  void sample(SampleId, const Vec3& p, double r, PotentialSample& o) const override {
    const double pen = (-0.1 + r) - p.y();
    if (pen <= 0.0) return;
    o.value = 0.5e3 * pen * pen;
    o.gradient = Vec3(0, -1e3 * pen, 0);
    o.hessian(1, 1) = 1e3;
  }
};

TEST(Invariants, SolveAllocatesNothingOnceSized) {
  RodModel m = test::straight_rod(50, Variant::midpoint);
  RodData d;
  make_data(m, d);
  Wall wall;
  d.potential = &wall;
  d.force.back() = Vec3(0, -2.0, 0.3);
  d.torque.back() = Vec3(0.1, 0, 0);  // exercises the block-LU path
  LinearConstraint c;
  c.node_a = 25;
  c.coef_a << 0, 0, 1, 0, 0, 0;
  d.constraints.push_back(c);
  SolverSettings s;
  s.load_steps = 2;
  RodData dr = d;  // copies allocate; only the solve below is counted
  const long before = g_allocs.load();
  const Status st = solve(m, dr, s);
  ASSERT_TRUE(set_first_active(m, dr, 10));
  place_rigidly(m, dr);
  const Status st2 = newton(m, dr, s, 1.0);
  const long after = g_allocs.load();
  EXPECT_TRUE(st.converged);
  EXPECT_TRUE(st2.converged);
  EXPECT_EQ(after - before, 0);
}

// a cantilever under a tip force and torque in 3 load steps (block-LU path): the same solve
// twice, with an unrelated solve between them, is bit-identical (no state outlives a call but
// what RodData carries), on every kernel this CPU runs. Bits are compared within one kernel
// only: the packed kernels sum in another order than the scalar one. Each kernel must also land
// on the stored equilibrium, so that a change which moves the solver's answer or its path fails
// here and not only one that makes it non-repeatable. The stored tip and iteration count are
// this code's (Release, GCC 12, x86-64; scalar, sse2, avx2 and avx512 all gave 12 iterations
// and tips within 3e-16 m of each other). The run ends at the round-off stop (residual ~1.5e-8,
// at the stiff rod's noise floor, not below the 1e-10 tolerance), which other rounding may
// reach one iteration sooner or later: hence the slack on the count.
constexpr double kTipX = 0.76237282969087161, kTipY = -0.57142456779545314, kTipZ = 0.13631199664453489;
constexpr double kTipTolerance = 1e-10;  // [m] rod of 1 m; the kernels' spread is ~3e-16
constexpr int kIterations = 12, kIterationSlack = 1;
TEST(Invariants, DeterministicBitForBit) {
  struct Result {
    std::uint64_t hash = 0;
    Vec3 tip = Vec3::Zero();
    int iterations = 0;
  };
  auto run = [] {
    RodModel m = test::straight_rod(40, Variant::midpoint);
    RodData d;
    make_data(m, d);
    d.force.back() = Vec3(0.3, -3.0, 1.0);
    d.torque.back() = Vec3(0.2, 0.1, 0.0);
    SolverSettings s;
    s.load_steps = 3;
    const Status st = solve(m, d, s);
    Result r;
    r.hash = 1469598103934665603ull;  // FNV-1a over the state bytes
    for (int i = 0; i < m.nnode(); ++i) {
      unsigned char buf[sizeof(double) * 12];
      std::memcpy(buf, d.pos[i].data(), sizeof(double) * 3);
      std::memcpy(buf + 24, d.rot[i].data(), sizeof(double) * 9);
      for (unsigned char b : buf) r.hash = (r.hash ^ b) * 1099511628211ull;
    }
    r.tip = d.pos.back();
    r.iterations = st.converged ? st.iterations : -1;
    return r;
  };
  auto other = [] {  // another problem through the same code paths
    RodModel m = test::straight_rod(25, Variant::midpoint);
    RodData d;
    make_data(m, d);
    d.force.back() = Vec3(0, 1.5, -0.5);
    return solve(m, d, SolverSettings{}).converged;
  };
  const std::string before = element_kernel();
  for (const char* k : {"scalar", "sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    const Result a = run();
    ASSERT_TRUE(other()) << k;
    const Result b = run();
    EXPECT_EQ(a.hash, b.hash) << k;
    EXPECT_LE((a.tip - Vec3(kTipX, kTipY, kTipZ)).norm(), kTipTolerance) << k;
    EXPECT_NEAR(a.iterations, kIterations, kIterationSlack) << k << " (-1: not converged)";
  }
  set_element_kernel(before.c_str());
}

TEST(Invariants, InternalForcesBalanceTheLoads) {
  // at equilibrium the clamp reaction (the elastic gradient at the clamped node) balances the
  // applied loads: sum of forces and of moments about the clamp vanish
  RodModel m = test::straight_rod(30, Variant::leftlog);
  RodData d;
  make_data(m, d);
  d.force[15] = Vec3(0.2, -1.0, 0.4);
  d.force.back() = Vec3(0, 0.5, -0.2);
  ASSERT_TRUE(solve(m, d, SolverSettings{}).converged);
  assemble(m, d, 1.0, false);
  // the total gradient at the clamped node is the reaction the clamp supplies; with the loads
  // it must sum to zero in force and in moment about the origin (the elastic energy is
  // invariant under rigid motions)
  Vec3 f = d.grad[0].head<3>(), t = d.grad[0].tail<3>() + d.pos[0].cross(d.grad[0].head<3>());
  double scale = 0.0;
  for (int i = 0; i < m.nnode(); ++i) {
    f += d.force[i];
    t += d.pos[i].cross(d.force[i]) + d.torque[i];
    scale += d.force[i].norm();
  }
  EXPECT_LT(f.norm(), 1e-9 * scale);
  EXPECT_LT(t.norm(), 1e-9 * scale);
  // and the free nodes are in equilibrium
  for (int i = 1; i < m.nnode(); ++i) EXPECT_LT(d.grad[i].norm(), 1e-6 * scale);
}

// a potential with a finite value whose gradient is NaN at one point: the assembly must report
// the state as unusable (+inf) although the energy is finite, with every element kernel
struct NanGradientAt : ExternalPotential {
  Vec3 at;
  void sample(SampleId, const Vec3& p, double, PotentialSample& o) const override {
    if ((p - at).norm() < 1e-4) o.gradient.y() = std::nan("");
  }
};

TEST(Invariants, NonFiniteGradientAloneMakesTheAssemblyInfinite) {
  RodModel m = test::straight_rod(40, Variant::midpoint);
  RodData d;
  make_data(m, d);
  NanGradientAt pot;
  d.potential = &pot;
  d.gauss_points = 1;
  const std::string before = element_kernel();
  for (const char* k : {"scalar", "sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    for (int e : {0, 17, 38}) {
      pot.at = 0.5 * (d.pos[e] + d.pos[e + 1]);  // element e's one Gauss point
      EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k << " element " << e;
      pot.at = Vec3(1e3, 1e3, 1e3);  // nowhere near: finite
      EXPECT_TRUE(std::isfinite(assemble(m, d, 1.0, true))) << k;
    }
  }
  set_element_kernel(before.c_str());
}

// every potential sample of a pass names its element and Gauss point: each (element, point) of
// the active range once, with the rule's count, in assemble and energy_at alike
struct RecordsSamples : ExternalPotential {
  mutable std::vector<int> seen;
  void sample(SampleId at, const Vec3&, double, PotentialSample&) const override {
    EXPECT_GE(at.point, 0);
    EXPECT_LT(at.point, at.points);
    seen.push_back(at.flat());
  }
};

TEST(Invariants, PotentialSamplesCarryTheirElementAndGaussPoint) {
  RodModel m = test::straight_rod(12, Variant::midpoint);
  RodData d;
  make_data(m, d);
  set_first_active(m, d, 3);  // samples of the active elements 3.. only
  RecordsSamples pot;
  d.potential = &pot;
  for (int ng = 1; ng <= 4; ++ng) {
    d.gauss_points = ng;
    std::vector<int> want;
    for (int e = d.first; e < m.nelem(); ++e)
      for (int g = 0; g < ng; ++g) want.push_back(e * ng + g);
    pot.seen.clear();
    assemble(m, d, 1.0, true);
    EXPECT_EQ(pot.seen, want) << ng << " points, assemble";
    pot.seen.clear();
    energy_at(m, d, 1.0, d.pos, d.rot, d.spin);
    EXPECT_EQ(pot.seen, want) << ng << " points, energy_at";
  }
}

// the dead loads' finiteness is checked where they are added (nodes without a load skip)
TEST(Invariants, NonFiniteDeadLoadMakesTheAssemblyInfinite) {
  RodModel m = test::straight_rod(40, Variant::midpoint);
  for (int e = 0; e < m.nelem(); ++e) {  // a rod with weight, so that gravity is a load
    ElementProps p = m.elem[e];
    p.mass_per_m = 1e-3;
    set_element(m, e, p);
  }
  RodData d;
  make_data(m, d);
  const std::string before = element_kernel();
  for (const char* k : {"scalar", "sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(k)) continue;
    d.force[0] = Vec3(std::nan(""), 0, 0);  // the clamped node sits at the origin: NaN * 0 in the work
    EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k;
    d.force[0].setZero();
    d.torque[23] = Vec3(0, std::numeric_limits<double>::infinity(), 0);
    EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k;
    d.torque[23].setZero();
    d.gravity = Vec3(0, -std::numeric_limits<double>::infinity(), 0);
    EXPECT_EQ(assemble(m, d, 1.0, true), std::numeric_limits<double>::infinity()) << k;
    d.gravity.setZero();
    EXPECT_TRUE(std::isfinite(assemble(m, d, 1.0, true))) << k;
  }
  set_element_kernel(before.c_str());
}

}  // namespace
}  // namespace cathlab::rod
