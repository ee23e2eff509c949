// fluoroscope — one image per call from the anatomy, the catheter pose and the C-arm.
//
// Design note. Per pixel the detector sees I = I0 exp(-tau) (Beer-Lambert) with
//
//   tau = tau_background + tau_catheter + tau_contrast
//
// tau_background (torso water ellipse, lungs, spine, ribs; body.hpp) is formed once per C-arm
// pose; the catheter and the contrast lumen are tube segments splatted every frame (tubes.hpp),
// the lumen with mu = mu_contrast * c (contrast.hpp), so a vessel without contrast adds nothing.
// Automatic brightness control holds the detector dose at the median background tau_ref of the
// field; quantum noise is Poisson, drawn as Gaussian in the log domain,
//
//   N = N_ref exp(-(tau - tau_ref)),  N_ref = dose * k_phi * pixel_area,  sigma_tau = 1/sqrt(N)
//
// so halving the dose raises the noise by sqrt(2). The noisy tau goes through a recursive
// filter f <- f + alpha (tau_noisy - f) (noise variance x alpha / (2 - alpha)); where the change
// exceeds motion_threshold_sigma noise sigmas the pixel takes the new value (motion-adaptive, as
// real systems do, so a moving tip leaves no trail of marker ghosts), then a display
// window (dense = dark). Roadmap: the filtered frame of peak opacification of the last bolus is
// kept as a mask and shown as 128 - g (f - mask): vessels white, catheter dark. Without the
// fluoro pedal the last image is held (LIH) and only the HUD changes. A circle the width of the
// detector is the field; corners are black and carry the HUD. While the C-arm moves the
// background is formed at half resolution and enlarged bilinearly; the first still frame forms
// it again in full. A frame allocates nothing, except when a bolus starts or the pose changes.
//
// Dose figures are model choices, not measurements: 10 nGy per frame at the detector (low-dose
// fluoro) and k_phi = 250 photons/(mm^2 nGy) (~60 kV beam) give ~150 photons per 0.24 mm pixel
// at 1024^2 over a 25 cm field, a visibly grainy image.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cathlab/render/anatomy.hpp"
#include "cathlab/render/body.hpp"
#include "cathlab/render/carm.hpp"
#include "cathlab/render/contrast.hpp"
#include "cathlab/render/hud.hpp"
#include "cathlab/render/image.hpp"
#include "cathlab/render/tubes.hpp"

namespace cathlab::render {

struct FluoroParams {
  double detector_dose_nGy = 10.0;         // per frame at the detector (ABC target)
  double photons_per_mm2_per_nGy = 250.0;  // k_phi, order of magnitude for a ~60 keV beam
  bool noise = true;                       // off: noise-free images (tests)
  std::uint64_t noise_seed = 1;
  double filter_weight = 0.35;             // alpha of the recursive filter, 1 = off
  double motion_threshold_sigma = 4.0;     // |new - filtered| above this many sigma: no lag
  double contrast_mu_per_m = 400.0;        // undiluted iodinated contrast, excess over blood
  double catheter_mu_per_m = 600.0;        // radio-opaque shaft (barium-loaded polymer + braid)
  double tip_marker_mu_per_m = 4000.0;     // platinum-iridium marker band, added to the shaft
  double window_low = -1.5;                // displayed tau - tau_ref range: white at low ...
  double window_high = 2.0;                // ... black at high
  double roadmap_gain = 110.0;             // grey levels per unit of tau in the subtracted view
  double tip_force_warning_n = 0.5;        // HUD warning threshold; no published value (§6 item 5)
  bool hud = true;
  // while the C-arm moves, form the background at half resolution (4x cheaper) and refine it
  // on the first still frame
  bool coarse_background_while_moving = true;
  ContrastParams contrast;
  BodyModel body = default_body();
};

void validate(const FluoroParams& p);

struct FrameInput {
  double t_s = 0.0;                          // simulation time [s], non-decreasing
  const CatheterPose* catheter = nullptr;    // null: no catheter in the patient
  CArmPose carm;
  bool fluoro_pedal = false;                 // x-ray on while pressed
  bool inject = false;                       // contrast key/pedal held
  bool roadmap = false;                      // show the subtracted roadmap when a mask exists
  // HUD-only figures from the simulation and the rig link
  double inserted_length_m = 0.0;
  double tip_wall_force_n = 0.0;
  LinkStatus link = LinkStatus::kNone;
  std::string rig_fault;  // HUD line for the rig's fault report; "" = none
};

struct FrameStats {
  std::int64_t frame = 0;
  bool live = false;               // this frame was exposed (pedal pressed)
  bool roadmap_shown = false;
  bool background_rebuilt = false;
  bool background_coarse = false;  // half-resolution background (C-arm moving)
  bool injecting = false;
  bool injection_refused = false;  // inject pressed with the tip outside every lumen
  double fluoro_time_s = 0.0;
  double contrast_used_m3 = 0.0;
  double max_concentration = 0.0;
  double tau_ref = 0.0;            // ABC reference optical depth
  double sigma_ref = 0.0;          // noise sigma in tau at the reference
  std::int64_t splat_pixels = 0;   // pixel evaluations of the dynamic tubes this frame
};

class Fluoroscope {
 public:
  Fluoroscope(const Anatomy& anatomy, int width_px, int height_px, FluoroParams params = {});
  Fluoroscope(const Fluoroscope&) = delete;  // the transport refers to the owned anatomy
  Fluoroscope& operator=(const Fluoroscope&) = delete;

  const Image& render(const FrameInput& in);

  const Image& image() const { return out_; }
  const FrameStats& stats() const { return stats_; }
  const CArm& carm() const { return *carm_; }
  const ContrastTransport& contrast() const { return contrast_; }
  const Anatomy& anatomy() const { return anatomy_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // noise-free optical-depth layers of the last exposed frame (height x width floats)
  const std::vector<float>& background_tau() const { return tau_bg_; }
  const std::vector<float>& catheter_tau() const { return tau_cath_; }
  const std::vector<float>& contrast_tau() const { return tau_con_; }
  // the displayed (filtered, noisy) tau of the last exposed frame
  const std::vector<float>& filtered_tau() const { return filt_; }

 private:
  void set_pose(const CArmPose& pose, bool coarse);
  void form_dynamic(const FrameInput& in);
  void compose(bool roadmap);

  Anatomy anatomy_;
  int width_, height_;
  FluoroParams params_;
  ContrastTransport contrast_;
  std::unique_ptr<CArm> carm_;
  bool have_pose_ = false;
  bool bg_coarse_ = false;             // background formed at half resolution (arm moving)
  std::vector<float> coarse_;

  std::vector<TubeSegment> lumen_;      // all vessel segments; mu set per frame
  std::vector<int> lumen_node_;         // graph index of each segment's first sample
  std::vector<std::size_t> lumen_skip_; // ascending: branch segments inside the parent lumen
  std::vector<TubeSegment> cath_;       // rebuilt per frame (capacity kept)
  std::vector<Eigen::Vector3d> scratch_pts_, scratch_band_;  // per-frame scratch, capacity kept
  std::vector<double> scratch_r_;
  std::vector<float> tau_bg_, tau_cath_, tau_con_, filt_, mask_;
  std::vector<int> row_x0_, row_x1_;    // circular field: [x0, x1) per row
  std::vector<float> normal_table_;     // Gaussian deviates
  std::vector<float> sigma_lut_, grey_lut_;
  std::uint32_t rng_ = 1;
  bool filt_valid_ = false, mask_valid_ = false;
  double mask_score_ = 0.0;
  bool mask_pending_ = false;
  bool inject_prev_ = false;
  double t_prev_ = 0.0;
  bool started_ = false;

  Image base_;  // last composed picture without HUD (held while the pedal is up)
  Image out_;
  FrameStats stats_;
};

}  // namespace cathlab::render
