// status words: every bit the protocol defines has its own text; nothing set reads "ok"
#include "cathlab/rig/status_text.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "rig.pb.h"

namespace cathlab::rig {
namespace {

TEST(StatusText, ZeroIsOk) { EXPECT_EQ(describe_status(0), "ok"); }

TEST(StatusText, EveryDefinedBitHasItsOwnWords) {
  std::set<std::string> seen;
  for (std::uint32_t bit = 1; bit <= cathlab_rig_StatusBit_STATUS_TX_DROPPED; bit <<= 1) {
    const char* t = status_bit_text(bit);
    ASSERT_NE(t, nullptr) << "bit 0x" << std::hex << bit;
    EXPECT_TRUE(seen.insert(t).second) << "two bits share the text " << t;
    EXPECT_EQ(describe_status(bit), t);
  }
  EXPECT_EQ(status_bit_text(cathlab_rig_StatusBit_STATUS_TX_DROPPED << 1), nullptr);
}

TEST(StatusText, HudCodesAreShortAndDistinct) {
  EXPECT_EQ(status_hud_text(0), "");
  std::set<std::string> seen;
  for (std::uint32_t bit = 1; bit <= cathlab_rig_StatusBit_STATUS_TX_DROPPED; bit <<= 1) {
    const std::string c = status_bit_code(bit);
    EXPECT_NE(c, "?");
    EXPECT_LE(c.size(), 8u) << c;
    EXPECT_TRUE(seen.insert(c).second) << c;
  }
  EXPECT_EQ(status_hud_text(cathlab_rig_StatusBit_STATUS_ENCODER_ERROR | cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED),
            "RIG FAULT ENC ERR CMD REJ");
}

TEST(StatusText, SeveralBitsAndAnUnknownOneAreAllNamed) {
  const std::string s = describe_status(cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED |
                                        cathlab_rig_StatusBit_STATUS_ENCODER_ERROR | 0x100u);
  EXPECT_EQ(s.find("encoder error"), 0u) << s;
  EXPECT_NE(s.find("; command rejected"), std::string::npos) << s;
  EXPECT_NE(s.find("unknown bit 0x100"), std::string::npos) << s;
}

}  // namespace
}  // namespace cathlab::rig
