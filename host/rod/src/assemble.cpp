// assemble — loops elements (elastic + potential) and nodes (dead loads) into gradient/Hessian.
#include "cathlab/rod/assemble.hpp"

#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "element.hpp"
#include "element_soa.hpp"

namespace cathlab::rod {

namespace {

struct Gauss {
  int n;
  double x[4];  // on [0, 1]
  double w[4];
};
inline const Gauss& gauss_rule(int n) {
  static const Gauss g1{1, {0.5}, {1.0}};
  static const Gauss g2{2, {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287}, {0.5, 0.5}};
  static const Gauss g3{3, {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417},
                        {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0}};
  static const Gauss g4{4,
                        {0.5 - 0.4305681557970263, 0.5 - 0.1699905217924281, 0.5 + 0.1699905217924281,
                         0.5 + 0.4305681557970263},
                        {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269}};
  if (n <= 1) return g1;
  if (n == 2) return g2;
  if (n == 3) return g3;
  return g4;
}

// every one of n doubles finite: the exponent field all ones is inf / NaN. An OR over the
// integer words, no branch per entry (it vectorises); a separate pass, so that it does not
// read back the loads loop's partial-vector stores (store forwarding stalls: measured +10 us
// per 1 000-element assembly when the check was folded into that loop)
bool all_finite(const double* x, int n) {
  // (b & exponent) + one exponent ulp carries into the sign bit exactly when the exponent is
  // all ones: and, add, or only (SSE2 has no 64-bit compare)
  constexpr std::uint64_t kExp = 0x7ff0000000000000ull, kUlp = 0x0010000000000000ull;
  std::uint64_t bad = 0;
  for (int i = 0; i < n; ++i) {
    std::uint64_t b;
    std::memcpy(&b, x + i, sizeof b);
    bad |= (b & kExp) + kUlp;
  }
  return (bad >> 63) == 0;
}

// any of the six components not +-0 (NaN included: it reaches the gradient as before)
bool has_load(const Vec3& f, const Vec3& t) {
  std::uint64_t w[6];
  std::memcpy(w, f.data(), 24);
  std::memcpy(w + 3, t.data(), 24);
  return ((w[0] | w[1] | w[2] | w[3] | w[4] | w[5]) << 1) != 0;
}

// element kernels: 0 scalar (element_eval), 1 sse2, 2 avx2, 3 avx512 (element_soa.hpp)
constexpr const char* kKernelNames[] = {"scalar", "sse2", "avx2", "avx512"};

int cpu_kernel() {
#if defined(CATHLAB_ROD_X86_KERNELS)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2 && __builtin_cpu_supports("avx512f")) return 3;
  if (avx2) return 2;
#endif
  return 1;
}

int parse_kernel(const char* name) {
  for (int i = 0; i < 4; ++i)
    if (std::strcmp(name, kKernelNames[i]) == 0) return i;
  return -1;
}

// the widest the CPU runs, capped by CATHLAB_ROD_KERNEL (read once)
std::atomic<int>& active_kernel() {
  static std::atomic<int> k{[] {
    int best = cpu_kernel();
    if (const char* env = std::getenv("CATHLAB_ROD_KERNEL")) {
      const int want = parse_kernel(env);
      if (want >= 0 && want < best) best = want;
    }
    return best;
  }()};
  return k;
}

struct PackedFns {
  soa::AssembleFn assemble;
  soa::EnergyFn energy;
};
PackedFns packed_fns(int k) {
#if defined(CATHLAB_ROD_X86_KERNELS)
  if (k == 3) return {soa::avx512::assemble, soa::avx512::energy};
  if (k == 2) return {soa::avx2::assemble, soa::avx2::energy};
#endif
  (void)k;
  return {soa::sse2::assemble, soa::sse2::energy};
}

// the packed kernel's strided views of the model and state (layout measured here, in Eigen's TU)
template <class T>
int stride_of() {
  static_assert(sizeof(T) % sizeof(double) == 0);
  return static_cast<int>(sizeof(T) / sizeof(double));
}
soa::Views views(const RodModel& m, const std::vector<Vec3>& pos, const std::vector<Mat3>& rot, int lo, int hi) {
  // the packed copy of the element constants must not have been bypassed (set_element)
  assert(element_constants_match(m, lo, hi));
  (void)lo, (void)hi;
  soa::Views v;
  v.pos = pos.data()->data();
  v.pos_stride = stride_of<Vec3>();
  v.rot = rot.data()->data();
  v.rot_stride = stride_of<Mat3>();
  v.cst = m.elem_cst.data();
  v.cst_stride = m.elem_cst_stride;
  return v;
}

// packed kernel for this model, or -1 for the scalar one (also for a model whose element
// constants were never packed, i.e. not made by build_model: the scalar kernel reads elem)
int kernel_for(const RodModel& m) {
  const int k = active_kernel().load(std::memory_order_relaxed);
  const bool packed_constants = m.elem_cst_stride >= m.nelem() &&
                                m.elem_cst.size() >= static_cast<std::size_t>(soa::kNcst) * m.elem_cst_stride;
  return (m.variant == Variant::leftlog || k == 0 || !packed_constants) ? -1 : k;
}

}  // namespace

int detail::active_packed_kernel() { return active_kernel().load(std::memory_order_relaxed); }

const char* element_kernel() { return kKernelNames[active_kernel().load()]; }

bool set_element_kernel(const char* name) {
  const int k = parse_kernel(name);
  if (k < 0 || k > cpu_kernel()) return false;
  active_kernel().store(k);
  return true;
}

double assemble(const RodModel& m, RodData& d, double lf, bool hessian) {
  return assemble_at(m, d, lf, hessian, d.pos, d.rot, d.spin);
}

double assemble_at(const RodModel& m, RodData& d, double lf, bool hessian, const std::vector<Vec3>& pos,
                   const std::vector<Mat3>& rot, const std::vector<Vec3>& spin) {
  const int lo = d.first, hi = m.nnode() - 1;
  const int k = kernel_for(m);
  const bool packed = k > 0 && hi > lo;
  // the packed kernel assigns every gradient but grad[lo]; the scalar loop adds to all
  if (packed) {
    d.grad[lo].setZero();
  } else {
    for (int i = lo; i <= hi; ++i) d.grad[i].setZero();
  }
  // element blocks are assigned where they are the first contribution (off[e], diag[e+1])
  // instead of zeroing everything first: same sums in the same order
  if (hessian) {
    d.hess.off[hi].setZero();
    d.hess.diag[lo].setZero();  // the only block that is added to before it is assigned
  }
  double e_el = 0.0, e_pot = 0.0, e_load = 0.0;
  bool bad_grad = false;
  const Gauss& gr = gauss_rule(d.gauss_points);
  // elastic part first, over all elements (packed or scalar kernel), then potential and loads:
  // both kernels make the same sums in the same order
  if (packed) {
    soa::Views v = views(m, pos, rot, lo, hi);
    v.diag = d.hess.diag.data()->data();
    v.off = d.hess.off.data()->data();
    v.blk_stride = stride_of<Mat6>();
    v.grad = d.grad.data()->data();
    v.strain = d.strain.data()->data();
    v.vec_stride = stride_of<Vec6>();
    v.energy = d.elem_energy.data();
    e_el = packed_fns(k).assemble(v, m.variant == Variant::midpoint ? 1 : 0, lo, hi, hessian ? 1 : 0);
  } else {
    detail::ElementEval ev;
    for (int e = lo; e < hi; ++e) {
      if (hessian) {  // blocks straight into the matrix: diag[e] += h_aa, off[e] = h_ab, diag[e+1] = h_bb
        ev.add_aa = &d.hess.diag[e];
        ev.set_ab = &d.hess.off[e];
        ev.set_bb = &d.hess.diag[e + 1];
      }
      detail::element_eval(m.variant, m.elem[e], pos[e], pos[e + 1], rot[e], rot[e + 1], hessian, ev);
      d.strain[e] = ev.strain;
      d.elem_energy[e] = ev.energy;
      e_el += ev.energy;
      d.grad[e] += ev.grad_a;
      d.grad[e + 1] += ev.grad_b;
    }
  }
  const bool gravity = d.gravity.squaredNorm() > 0.0;
  for (int e = lo; e < hi && (gravity || d.potential != nullptr); ++e) {
    const ElementProps& ep = m.elem[e];
    // distributed dead load, consistent (linear) lumping
    if (gravity && ep.mass_per_m > 0.0) {
      const Vec3 q = lf * ep.mass_per_m * ep.length * 0.5 * d.gravity;  // [N] per node
      bad_grad = bad_grad || !all_finite(q.data(), 3);
      e_load -= q.dot(pos[e] + pos[e + 1]);
      d.grad[e].head<3>() -= q;
      d.grad[e + 1].head<3>() -= q;
    }
    // external potential along the element, x(s) = (1 - s) p_e + s p_{e+1}
    if (d.potential != nullptr) {
      for (int g = 0; g < gr.n; ++g) {
        const double s = gr.x[g], wl = gr.w[g] * ep.length;
        const Vec3 x = (1.0 - s) * pos[e] + s * pos[e + 1];
        PotentialSample ps;
        d.potential->sample_with_spin(SampleId{e, g, gr.n}, x, (1.0 - s) * spin[e] + s * spin[e + 1], ep.radius, ps);
        bad_grad = bad_grad || !all_finite(ps.gradient.data(), 3) || (ps.has_spin && !all_finite(ps.spin_gradient.data(), 3));
        e_pot += wl * ps.value;
        d.grad[e].head<3>() += wl * (1.0 - s) * ps.gradient;
        d.grad[e + 1].head<3>() += wl * s * ps.gradient;
        if (hessian) {
          d.hess.diag[e].topLeftCorner<3, 3>() += wl * (1.0 - s) * (1.0 - s) * ps.hessian;
          d.hess.off[e].topLeftCorner<3, 3>() += wl * (1.0 - s) * s * ps.hessian;
          d.hess.diag[e + 1].topLeftCorner<3, 3>() += wl * s * s * ps.hessian;
        }
        if (ps.has_spin) {  // the spin enters like the position: linear interpolation
          d.grad[e].tail<3>() += wl * (1.0 - s) * ps.spin_gradient;
          d.grad[e + 1].tail<3>() += wl * s * ps.spin_gradient;
          if (hessian) {
            const double waa = wl * (1.0 - s) * (1.0 - s), wab = wl * (1.0 - s) * s, wbb = wl * s * s;
            const Mat3 sp = ps.hessian_ps.transpose();
            for (auto [blk, w] : {std::pair<Mat6*, double>{&d.hess.diag[e], waa}, {&d.hess.off[e], wab},
                                  {&d.hess.diag[e + 1], wbb}}) {
              blk->topRightCorner<3, 3>() += w * ps.hessian_ps;
              blk->bottomLeftCorner<3, 3>() += w * sp;
              blk->bottomRightCorner<3, 3>() += w * ps.hessian_ss;
            }
          }
        }
      }
    }
  }
  // dead loads sit on a few nodes (a tip force) or none (navigation): the nodes without one
  // skip, which adds nothing to the sums (the same sums as the dense loop, with x - 0 = x)
  for (int i = lo; i <= hi; ++i) {
    if (!has_load(d.force[i], d.torque[i])) continue;
    const Vec3 f = lf * d.force[i], t = lf * d.torque[i];
    bad_grad = bad_grad || !all_finite(f.data(), 3) || !all_finite(t.data(), 3);
    e_load -= f.dot(pos[i]) + t.dot(spin[i]);
    d.grad[i].head<3>() -= f;
    d.grad[i].tail<3>() -= t;
  }
  d.elastic_energy = e_el;
  d.potential_energy = e_pot;
  d.load_energy = e_load;
  const double e = e_el + e_pot + e_load;
  // the gradient's finiteness: the packed kernel checks what it stores (NaN e_el otherwise), the
  // terms added here are checked as they come (potential samples, gravity, dead loads); the
  // scalar kernel's gradient gets a pass of its own
  if (!packed) bad_grad = bad_grad || !all_finite(d.grad[lo].data(), 6 * (hi - lo + 1));
  if (!std::isfinite(e) || bad_grad) return std::numeric_limits<double>::infinity();
  return e;
}

double energy_at(const RodModel& m, const RodData& d, double lf, const std::vector<Vec3>& pos,
                 const std::vector<Mat3>& rot, const std::vector<Vec3>& spin) {
  const int lo = d.first, hi = m.nnode() - 1;
  double e = 0.0;
  const Gauss& gr = gauss_rule(d.gauss_points);
  // elastic energy first (packed or scalar kernel, the same sum order), then the rest
  if (const int k = kernel_for(m); k > 0 && hi > lo) {
    e = packed_fns(k).energy(views(m, pos, rot, lo, hi), m.variant == Variant::midpoint ? 1 : 0, lo, hi);
  } else {
    for (int el = lo; el < hi; ++el) {
      const Vec6 s = detail::element_strain(m.variant, m.elem[el], pos[el], pos[el + 1], rot[el], rot[el + 1]);
      e += 0.5 * s.dot(detail::kmul(m.elem[el].k, s));
    }
  }
  const bool gravity = d.gravity.squaredNorm() > 0.0;
  for (int el = lo; el < hi && (gravity || d.potential != nullptr); ++el) {
    const ElementProps& ep = m.elem[el];
    if (gravity && ep.mass_per_m > 0.0) {
      const Vec3 q = lf * ep.mass_per_m * ep.length * 0.5 * d.gravity;
      e -= q.dot(pos[el] + pos[el + 1]);
    }
    if (d.potential != nullptr) {
      for (int g = 0; g < gr.n; ++g) {
        const double s0 = gr.x[g];
        PotentialSample ps;
        d.potential->sample_with_spin(SampleId{el, g, gr.n}, (1.0 - s0) * pos[el] + s0 * pos[el + 1],
                                      (1.0 - s0) * spin[el] + s0 * spin[el + 1], ep.radius, ps);
        e += gr.w[g] * ep.length * ps.value;
      }
    }
  }
  for (int i = lo; i <= hi; ++i) e -= lf * (d.force[i].dot(pos[i]) + d.torque[i].dot(spin[i]));
  if (!std::isfinite(e)) return std::numeric_limits<double>::infinity();
  return e;
}

}  // namespace cathlab::rod
