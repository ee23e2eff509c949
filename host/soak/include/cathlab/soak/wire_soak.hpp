// soak — the fault-injection soak of the whole host path: a flood of frames with known
// content into a pty, through PosixPort, the Link's reader thread, decoder, SeqTracker and
// SPSC queue, to a consumer that checks every accepted sample against what was sent.
//
// The sender answers the handshake with the firmware (SimFirmware), then writes `frames` RigFrames as fast as
// the pty takes them. Frame k carries pseudo-random counts (a function of k), so an accepted
// frame with any wrong field is caught. Per frame: dropped with drop_probability, else
// corrupted with corrupt_probability (1..3 flipped bits, or one byte overwritten). The last
// `clean_tail` frames are never faulted, so every gap is closed by a later good frame.
#pragma once

#include <cstdint>
#include <string>

namespace cathlab::soak {

struct WireSoakConfig {
  std::uint64_t frames{1000000};
  double drop_probability{0.001};
  double corrupt_probability{0.01};
  std::uint64_t seed{20261213};
  std::uint32_t clean_tail{16};
  int timeout_s{120};  // give up (result.completed = false) after this long
};

struct WireSoakResult {
  bool completed{false};
  std::string error;
  double seconds{0.0};
  std::uint64_t sent{0};          // frames written (not dropped)
  std::uint64_t dropped{0};       // frames the sender dropped
  std::uint64_t corrupted{0};     // frames the sender corrupted
  std::uint64_t accepted{0};      // samples the consumer got
  std::uint64_t wrong{0};         // accepted samples whose content differs from what was sent
  std::uint64_t corrupted_accepted{0};  // accepted samples that had been corrupted
  std::uint64_t missing{0};       // seqs never accepted between the first and the last
  std::uint64_t missing_runs{0};  // maximal runs of missing seqs
  std::uint64_t collateral{0};    // missing frames that were sent intact (a neighbour's corruption hit them)
  std::uint64_t link_lost{0};     // the link's count of lost frames
  std::uint64_t link_gaps{0};
  std::uint64_t link_errors{0};   // CRC + COBS + framing + decode
  std::uint64_t link_crc{0};
  std::uint64_t queue_overflows{0};
  std::uint64_t bytes{0};
  // every gap counted: the link's lost / gaps equal what the consumer saw missing
  bool gaps_exact() const { return link_lost == missing && link_gaps == missing_runs; }
};

WireSoakResult run_wire_soak(const WireSoakConfig& cfg);

}  // namespace cathlab::soak
