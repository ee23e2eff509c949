// builtin — the built-in scenes. Anatomy numbers cite docs/references.md ("REFERENCES") by section
// and row; values marked "assumed" are not in REFERENCES (its section 6 lists them as not found).
#include "cathlab/vessel/builtin.hpp"

#include <cmath>
#include <cstdlib>
#include <numbers>

#include <Eigen/Geometry>

#include "cathlab/vessel/error.hpp"

namespace cathlab::vessel {

namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;

VesselDef straight(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r0, double r1,
                   const std::string& parent = "") {
  VesselDef v;
  v.name = name;
  v.points_m = {a, b};
  v.radii_m = {r0, r1};
  v.parent = parent;
  return v;
}

// a branch leaving p0 along d1, then turning towards d2: 3 control points; the length outside
// the parent (from its wall) is len_m, so the centreline runs r_parent further (REFERENCES lengths
// are ostium-to-end)
VesselDef branch(const std::string& name, const std::string& parent, const Eigen::Vector3d& p0, Eigen::Vector3d d1,
                 Eigen::Vector3d d2, double len_m, double r_parent_m, double r0_m, double r1_m) {
  d1.normalize();
  d2.normalize();
  VesselDef v;
  v.name = name;
  v.parent = parent;
  const Eigen::Vector3d p1 = p0 + (r_parent_m + 0.5 * len_m) * d1;
  const Eigen::Vector3d p2 = p1 + 0.5 * len_m * d2;
  v.points_m = {p0, p1, p2};
  v.radii_m = {r0_m, 0.5 * (r0_m + r1_m), r1_m};
  v.tangent_start = d1;
  return v;
}

}  // namespace

SceneDef y_tube_scene(const YTubeParams& p) {
  SceneDef sc;
  sc.name = "y_tube";
  sc.description = "paper Section 5 Y-tube: radius 1 unit, trunk 6 and branches 6 units at +-30 deg, unit 10 mm";
  const double u = p.unit_m;
  const double a = p.half_angle_deg * kDeg;
  const Eigen::Vector3d top(0, 0, p.trunk_units * u);
  sc.tree.vessels.push_back(straight("trunk", Eigen::Vector3d::Zero(), top, u, u));
  sc.tree.vessels.push_back(straight("left", top, top + p.branch_units * u * Eigen::Vector3d(std::sin(a), 0, std::cos(a)),
                                     u, u, "trunk"));
  sc.tree.vessels.push_back(straight("right", top, top + p.branch_units * u * Eigen::Vector3d(-std::sin(a), 0, std::cos(a)),
                                     u, u, "trunk"));
  sc.access_p_W = Eigen::Vector3d(0, 0, 0.5 * u);
  sc.access_dir_W = Eigen::Vector3d::UnitZ();
  sc.catheter_length_m = 10 * u;
  return sc;
}

SceneDef straight_tube_scene(double length_m, double radius_m) {
  SceneDef sc;
  sc.name = "straight_tube";
  sc.description = "straight tube along +z";
  sc.tree.vessels.push_back(straight("tube", Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, length_m), radius_m, radius_m));
  sc.access_p_W = Eigen::Vector3d(0, 0, std::min(0.01, 0.1 * length_m));
  sc.access_dir_W = Eigen::Vector3d::UnitZ();
  return sc;
}

SceneDef torus_tube_scene(double bend_radius_m, double radius_m, double sweep_deg) {
  SceneDef sc;
  sc.name = "torus_tube";
  sc.description = "constant-curvature tube: circular arc in z = 0";
  VesselDef v;
  v.name = "arc";
  // one control point per 7.5 degrees keeps the spline within ~1e-6 of the circle
  const int n = std::max(3, static_cast<int>(std::ceil(sweep_deg / 7.5)) + 1);
  for (int i = 0; i < n; ++i) {
    const double th = sweep_deg * kDeg * i / (n - 1);
    v.points_m.emplace_back(bend_radius_m * std::cos(th), bend_radius_m * std::sin(th), 0);
    v.radii_m.push_back(radius_m);
  }
  v.tangent_start = Eigen::Vector3d(0, 1, 0);
  const double th1 = sweep_deg * kDeg;
  v.tangent_end = Eigen::Vector3d(-std::sin(th1), std::cos(th1), 0);
  sc.tree.vessels.push_back(v);
  // sheath 10 degrees into the arc, pointing along it
  const double th0 = 10 * kDeg;
  sc.access_p_W = Eigen::Vector3d(bend_radius_m * std::cos(th0), bend_radius_m * std::sin(th0), 0);
  sc.access_dir_W = Eigen::Vector3d(-std::sin(th0), std::cos(th0), 0);
  return sc;
}

SceneDef aortic_arch_scene(ArchType type) {
  SceneDef sc;
  const char* tname = type == ArchType::I ? "I" : type == ArchType::II ? "II" : "III";
  sc.name = std::string("aortic_arch_") + tname;
  sc.description = std::string("parametric aortic arch, type ") + tname +
                   ", great vessels and right femoral access (LPS, origin at the aortic root)";
  auto& vs = sc.tree.vessels;

  // --- aorta. diameters: Hager et al. 2002 (REFERENCES 3.2): sinus 29.8, ascending 30.9, just
  // proximal to the innominate 29.4, proximal transverse arch 27.7, distal transverse arch 26.1,
  // isthmus 24.7, diaphragm 24.3 mm.
  const double asc_len = 40 * kMm;   // 1-D network model "asc. aorta L 40" (REFERENCES 3.3, SIM)
  const double arch_a = 30 * kMm;    // arch half-width: assumed (not in REFERENCES)
  const double arch_b = 34 * kMm;    // semi-height: apex 74 mm above the root = arch height 74 mm
                                     // (Wan et al. 2022, men, REFERENCES 3.1; their baseline differs)
  // arch plane: the BCT-LSA line makes 50.3 deg with the sagittal plane (Yan Yu 2017, REFERENCES 3.3)
  const Eigen::Vector3d u_arch(std::sin(50.3 * kDeg), std::cos(50.3 * kDeg), 0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d asc_top = asc_len * z;
  const Eigen::Vector3d centre = asc_top + arch_a * u_arch;
  auto arch_point = [&](double th) { return Eigen::Vector3d(centre - arch_a * std::cos(th) * u_arch + arch_b * std::sin(th) * z); };

  vs.push_back({"ascending_aorta", {Eigen::Vector3d::Zero(), 0.5 * asc_top, asc_top},
                {14.9 * kMm, 15.45 * kMm, 14.7 * kMm}, z, z, "", Flow::along_s});

  VesselDef arch;
  arch.name = "aortic_arch";
  arch.parent = "ascending_aorta";
  constexpr int kArchPts = 13;
  for (int i = 0; i < kArchPts; ++i) {
    const double th = std::numbers::pi * i / (kArchPts - 1);
    arch.points_m.push_back(arch_point(th));
    // piecewise linear in angle through 29.4 (start), 27.7 (1/3), 26.1 (2/3), 24.7 (end) mm diameter
    const double f = 3.0 * i / (kArchPts - 1);
    const double dia[4] = {29.4, 27.7, 26.1, 24.7};
    const int k = std::min(2, static_cast<int>(f));
    arch.radii_m.push_back(0.5 * kMm * (dia[k] + (dia[k + 1] - dia[k]) * (f - k)));
  }
  arch.tangent_start = z;
  arch.tangent_end = -z;
  vs.push_back(arch);

  const Eigen::Vector3d desc_top = arch_point(std::numbers::pi);
  const double desc_len = 156 * kMm;  // 1-D network model "thoracic aorta L 156" (REFERENCES 3.3, SIM)
  // the descending aorta drifts 26 mm towards the midline on its way to the diaphragm, and the
  // abdominal aorta 5 mm more and 8 mm anterior (assumed: it lies just left of the spine)
  const Eigen::Vector3d diaphragm = desc_top + Eigen::Vector3d(-26 * kMm, 0, -desc_len);
  const Eigen::Vector3d desc_mid = desc_top + Eigen::Vector3d(-9 * kMm, 0, -0.5 * desc_len);
  // abdominal aorta: 130 mm diaphragm to bifurcation is assumed (femoral-to-arch distance is not
  // in REFERENCES, section 6 item 6); bifurcation diameter 15.0 mm: infrarenal aorta by
  // ultrasound, men (JRRS, REFERENCES 3.4; the angiographic 18.7 mm includes magnification)
  const double abd_len = 130 * kMm;
  const Eigen::Vector3d bif = diaphragm + Eigen::Vector3d(-5 * kMm, -8 * kMm, -abd_len);
  const Eigen::Vector3d abd_dir = (bif - diaphragm).normalized();
  vs.push_back({"descending_aorta", {desc_top, desc_mid, diaphragm}, {12.35 * kMm, 12.25 * kMm, 12.15 * kMm}, -z,
                abd_dir, "aortic_arch", Flow::along_s});
  vs.push_back(straight("abdominal_aorta", diaphragm, bif, 12.15 * kMm, 7.5 * kMm, "descending_aorta"));

  // --- great vessels. the BCT origin sits below the top of the arch by k LCCA diameters,
  // k = 0.5 / 1.5 / 2.5 for types I / II / III (REFERENCES 3.1); LCCA origin diameter 8.28 mm
  const double d_lcca = 8.28 * kMm;  // Yan Yu 2017 origin diameters BCT/LCCA/LSA 12.50/8.28/10.41 (3.3)
  const double k = type == ArchType::I ? 0.5 : type == ArchType::II ? 1.5 : 2.5;
  const double th_bct = std::asin(1.0 - k * d_lcca / arch_b);
  // ostia along the arch: gap + half diameters, BCT-LCCA 4.39 + (12.50 + 8.28)/2, LCCA-LSA
  // 6.43 + (8.28 + 10.41)/2 mm (Yan Yu 2017, REFERENCES 3.3)
  const double gap1 = (4.39 + 0.5 * (12.50 + 8.28)) * kMm, gap2 = (6.43 + 0.5 * (8.28 + 10.41)) * kMm;
  auto advance = [&](double th, double dist) {
    // walk along the ellipse by arc length dist
    const int steps = 2000;
    double acc = 0;
    const double dth = (std::numbers::pi - th) / steps;
    for (int i = 0; i < steps && acc < dist; ++i) {
      acc += (arch_point(th + dth) - arch_point(th)).norm();
      th += dth;
    }
    return th;
  };
  const double th_lcca = advance(th_bct, gap1), th_lsa = advance(th_lcca, gap2);
  auto arch_r = [&](double th) {
    const double f = 3.0 * th / std::numbers::pi;
    const double dia[4] = {29.4, 27.7, 26.1, 24.7};
    const int i = std::min(2, static_cast<int>(f));
    return 0.5 * kMm * (dia[i] + (dia[i + 1] - dia[i]) * (f - i));
  };
  // 1-D network model (REFERENCES 3.3, SIM): BCT L 34 r 6.2; RCCA L 177, LCCA L 208;
  // subclavians L 34 r 4.23. CCA diameter 6.5 mm (men, REFERENCES 3.3, S). Directions assumed.
  const Eigen::Vector3d p_bct = arch_point(th_bct);
  VesselDef bct = branch("brachiocephalic_trunk", "aortic_arch", p_bct, {-0.3, -0.1, 1}, {-0.5, -0.1, 1}, 34 * kMm,
                         arch_r(th_bct), 6.25 * kMm, 6.2 * kMm);
  vs.push_back(bct);
  const Eigen::Vector3d bct_end = bct.points_m.back();
  vs.push_back(branch("right_subclavian", "brachiocephalic_trunk", bct_end, {-1, 0, 0.4}, {-1, 0.1, -0.2}, 34 * kMm,
                      6.2 * kMm, 4.6 * kMm, 4.23 * kMm));
  vs.push_back(branch("right_common_carotid", "brachiocephalic_trunk", bct_end, {-0.1, -0.05, 1}, {0, -0.1, 1},
                      177 * kMm, 6.2 * kMm, 3.6 * kMm, 3.25 * kMm));
  vs.push_back(branch("left_common_carotid", "aortic_arch", arch_point(th_lcca), {0.1, 0, 1}, {0.05, -0.05, 1},
                      208 * kMm, arch_r(th_lcca), 4.14 * kMm, 3.25 * kMm));
  vs.push_back(branch("left_subclavian", "aortic_arch", arch_point(th_lsa), {0.3, 0.1, 1}, {1, 0.1, 0.2}, 34 * kMm,
                      arch_r(th_lsa), 5.2 * kMm, 4.23 * kMm));

  // --- iliac and femoral, both sides; right = -x. Saudi CTA e-poster (REFERENCES 3.4):
  // CIA / EIA / CFA diameters 9 / 7.5 / 7.3 mm; lengths CIA 3.5–12 cm, EIA 6–12 cm (textbook,
  // 3.4): 60 and 90 mm taken; CFA length 43.3 mm (CCI 2001, n = 200, 3.4). Angles assumed.
  for (int side : {-1, 1}) {
    const std::string s = side < 0 ? "right_" : "left_";
    VesselDef cia = branch(s + "common_iliac", "abdominal_aorta", bif, {side * std::sin(25 * kDeg), -0.1, -std::cos(25 * kDeg)},
                           {side * 0.3, -0.15, -1}, 60 * kMm, 0.0, 4.5 * kMm, 4.5 * kMm);
    vs.push_back(cia);
    VesselDef eia = branch(s + "external_iliac", s + "common_iliac", cia.points_m.back(), {side * 0.3, -0.15, -1},
                           {side * 0.1, -0.5, -1}, 90 * kMm, 0.0, 3.75 * kMm, 3.75 * kMm);
    vs.push_back(eia);
    vs.push_back(branch(s + "common_femoral", s + "external_iliac", eia.points_m.back(), {side * 0.1, -0.5, -1},
                        {0, -0.2, -1}, 43.3 * kMm, 0.0, 3.65 * kMm, 3.65 * kMm));
  }

  // sheath in the right CFA, 70% down its length, pointing retrograde (towards the heart)
  for (const VesselDef& v : vs) {
    if (v.name != "right_common_femoral") continue;
    const Eigen::Vector3d a = v.points_m[1], b = v.points_m[2];
    sc.access_p_W = a + 0.4 * (b - a);
    sc.access_dir_W = (a - b).normalized();
  }
  sc.catheter_length_m = 1.0;  // 100 cm for cerebral work from the groin (SeekhealthZ, REFERENCES 1.1)
  // LAO 30 opens the arch (assumed, common practice); isocentre at the arch
  sc.c_arm.lao_deg = 30;
  sc.c_arm.isocentre_W = centre;
  return sc;
}

TreeDef synthetic_tree(int nvessels) {
  // vessel i > 0 branches off vessel (i - 1) / 3 at one of three stations, alternating sides;
  // each vessel bends gently in its own plane so the index sees curved pieces
  TreeDef def;
  struct Frame {
    Eigen::Vector3d p, t, n;
  };
  std::vector<Frame> starts;
  for (int i = 0; i < nvessels; ++i) {
    Frame f;
    double r0;
    std::string parent;
    if (i == 0) {
      f = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
      r0 = 6 * kMm;
    } else {
      const int pi = (i - 1) / 3, station = (i - 1) % 3;
      const VesselDef& pv = def.vessels[pi];
      const int k = 2 + 2 * station;  // control points 2, 4, 6 of the parent
      const Eigen::Vector3d t = (pv.points_m[k + 1] - pv.points_m[k - 1]).normalized();
      Eigen::Vector3d side = t.cross(starts[pi].n);
      if (side.norm() < 1e-6) side = t.unitOrthogonal();
      side.normalize();
      const double turn = (station % 2 ? 1.0 : -1.0) * 50 * kDeg;
      const Eigen::Vector3d dir = Eigen::AngleAxisd(turn, side.cross(t).normalized()) * t;
      f = {pv.points_m[k], dir.normalized(), side};
      r0 = std::max(2 * kMm, 0.75 * pv.radii_m[k]);
      parent = pv.name;
    }
    starts.push_back(f);
    VesselDef v;
    v.name = std::string("s").append(std::to_string(i));
    v.parent = parent;
    Eigen::Vector3d p = f.p, t = f.t;
    const Eigen::Vector3d axis = f.n;
    for (int j = 0; j < 9; ++j) {
      v.points_m.push_back(p);
      v.radii_m.push_back(r0 * (1.0 - 0.2 * j / 8.0));
      t = Eigen::AngleAxisd(6 * kDeg, axis) * t;
      p += 7.5 * kMm * t;
    }
    def.vessels.push_back(v);
  }
  return def;
}

std::vector<std::string> builtin_scene_names() {
  return {"y_tube", "straight_tube", "torus_tube", "aortic_arch_I", "aortic_arch_II", "aortic_arch_III"};
}

SceneDef builtin_scene_def(std::string_view name) {
  if (name == "y_tube") return y_tube_scene();
  if (name == "straight_tube") return straight_tube_scene();
  if (name == "torus_tube") return torus_tube_scene();
  if (name == "aortic_arch" || name == "aortic_arch_I") return aortic_arch_scene(ArchType::I);
  if (name == "aortic_arch_II") return aortic_arch_scene(ArchType::II);
  if (name == "aortic_arch_III") return aortic_arch_scene(ArchType::III);
  if (name.starts_with("synthetic_")) {
    const std::string num(name.substr(10));
    char* end = nullptr;
    const long n = std::strtol(num.c_str(), &end, 10);
    if (!num.empty() && *end == '\0' && n >= 1 && n <= 10000) {
      SceneDef sc;
      sc.name = std::string(name);
      sc.description = "synthetic tree of " + num + " vessels";
      sc.tree = synthetic_tree(static_cast<int>(n));
      sc.access_p_W = Eigen::Vector3d(0, 0, 0.005);
      sc.access_dir_W = Eigen::Vector3d::UnitZ();
      return sc;
    }
  }
  std::string known;
  for (const auto& n : builtin_scene_names()) known += " " + n;
  throw Error("builtin scene '" + std::string(name) + "' is unknown; known:" + known + " synthetic_<n>");
}

}  // namespace cathlab::vessel
