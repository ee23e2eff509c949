#include "cathlab/units.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <type_traits>

namespace cathlab {
namespace {

TEST(Units, MillimetreMetreConversionRoundTrips) {
  const Millimetres a(12.5);
  EXPECT_DOUBLE_EQ(to_metres(a).value, 0.0125);
  EXPECT_DOUBLE_EQ(to_mm(to_metres(a)).value, 12.5);
}

// the unit is the type: mixing units does not compile, and arithmetic keeps the type
template <class A, class B>
concept Addable = requires(A a, B b) { a + b; };
template <class A, class B>
concept Comparable = requires(A a, B b) { a < b; };
static_assert(Addable<Millimetres, Millimetres>);
static_assert(!Addable<Millimetres, Metres>);
static_assert(!Addable<Millimetres, Radians>);
static_assert(!Addable<Millimetres, double>);
static_assert(!Comparable<Metres, Millimetres>);
static_assert(!std::is_convertible_v<double, Millimetres>);  // explicit construction only
static_assert(std::is_same_v<decltype(Millimetres{} * 2.0), Millimetres>);
static_assert(std::is_same_v<decltype(Millimetres{} / Millimetres{}), double>);

TEST(Units, QuantityArithmeticKeepsUnit) {
  using namespace literals;
  const Millimetres s = 2.0_mm + 3.5_mm - 1.0_mm;
  EXPECT_DOUBLE_EQ(s.value, 4.5);
  EXPECT_DOUBLE_EQ((s * 2.0).value, 9.0);
  EXPECT_DOUBLE_EQ(s / 1.5_mm, 3.0);
  EXPECT_LT(1.0_mm, 2.0_mm);
}

TEST(Units, CountDeltaIsExactAcrossWrapInBothDirections) {
  const Counts near_max(std::numeric_limits<std::int32_t>::max() - 2);
  const Counts past = count_add(near_max, 5);  // wraps to negative
  EXPECT_LT(past.raw, 0);
  EXPECT_EQ(count_delta(near_max, past), 5);
  EXPECT_EQ(count_delta(past, near_max), -5);

  const Counts near_min(std::numeric_limits<std::int32_t>::min() + 1);
  const Counts before = count_add(near_min, -3);
  EXPECT_GT(before.raw, 0);
  EXPECT_EQ(count_delta(near_min, before), -3);
}

TEST(Units, CountDeltaSumsToNetMotionOverManyWraps) {
  // drive 10 full 2^32 wraps forward in big steps and back: the sum of deltas is the motion
  Counts c(0);
  std::int64_t net = 0;
  const std::int32_t step = 1'000'000'007;
  for (int i = 0; i < 43; ++i) {
    const Counts next = count_add(c, step);
    net += count_delta(c, next);
    c = next;
  }
  EXPECT_EQ(net, 43LL * step);
}

}  // namespace
}  // namespace cathlab
