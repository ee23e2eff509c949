// firmware regression of a fuzz finding: ZeroCounters with an axis value outside the Axis
// enum (proto3 enums are open on the wire) was read as the enum, which is UB (UBSan: "load of
// value 54, which is not a valid value for type cathlab_rig_Axis"); it must be rejected and
// change no counter.
#include <gtest/gtest.h>

#include <cstring>

#include "cathlab_fw/app.hpp"
#include "fake_board.hpp"

namespace {

using namespace cathlab;

TEST(FwRegression, ZeroWithAnAxisOutsideTheEnumIsRejected) {
  fake::reset();
  fw::App app;
  fake::Host host;
  app.init();
  host.drain();
  fake::board().raw[fw::kInsertion] = 120;
  fake::board().raw[fw::kTwist] = 77;
  for (int i = 0; i < 3; ++i) {
    fake::board().tick();
    app.poll();
  }
  const auto ins = app.counts(fw::kInsertion), tw = app.counts(fw::kTwist);
  ASSERT_NE(ins, 0);
  ASSERT_NE(tw, 0);
  for (std::uint32_t v : {54u, 4u, 0x80000000u}) {
    const std::uint32_t rejected = app.commands_rejected();
    cathlab_rig_HostCommand c = fake::cmd_zero(cathlab_rig_Axis_AXIS_BOTH);
    std::memcpy(&c.body.zero.axis, &v, sizeof v);  // what nanopb stores for that wire value
    host.send(c);
    app.poll();
    EXPECT_EQ(app.commands_rejected(), rejected + 1) << v;
    EXPECT_EQ(app.counts(fw::kInsertion), ins) << v;
    EXPECT_EQ(app.counts(fw::kTwist), tw) << v;
  }
}

}  // namespace
