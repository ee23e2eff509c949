// units — unit-carrying scalar types for the edges of the system.
//
// Inside the physics everything is SI double (metres, radians, newtons); these types are for
// the places where units change: encoder counts on the wire, millimetres in files and on screen,
// microseconds of device time. Conversions are explicit and named, so a quantity's unit can be
// read off its type or its name. Header-only, constexpr, no heap: builds for the MCU too.
#pragma once

#include <compare>
#include <cstdint>

namespace cathlab {

// a double tagged with its unit; arithmetic only between equal units
template <class Tag>
struct Quantity {
  double value{0.0};
  constexpr Quantity() = default;
  constexpr explicit Quantity(double v) : value(v) {}
  constexpr Quantity operator+(Quantity o) const { return Quantity(value + o.value); }
  constexpr Quantity operator-(Quantity o) const { return Quantity(value - o.value); }
  constexpr Quantity operator-() const { return Quantity(-value); }
  constexpr Quantity operator*(double k) const { return Quantity(value * k); }
  constexpr Quantity operator/(double k) const { return Quantity(value / k); }
  constexpr double operator/(Quantity o) const { return value / o.value; }
  constexpr Quantity& operator+=(Quantity o) { value += o.value; return *this; }
  constexpr Quantity& operator-=(Quantity o) { value -= o.value; return *this; }
  constexpr bool operator==(const Quantity&) const = default;
  constexpr auto operator<=>(const Quantity&) const = default;
};

struct MetreTag {};
struct MillimetreTag {};
struct RadianTag {};
struct SecondTag {};

using Metres = Quantity<MetreTag>;
using Millimetres = Quantity<MillimetreTag>;
using Radians = Quantity<RadianTag>;
using Seconds = Quantity<SecondTag>;

constexpr Metres to_metres(Millimetres mm) { return Metres(mm.value * 1e-3); }
constexpr Millimetres to_mm(Metres m) { return Millimetres(m.value * 1e3); }

namespace literals {
constexpr Millimetres operator""_mm(long double v) { return Millimetres(static_cast<double>(v)); }
constexpr Millimetres operator""_mm(unsigned long long v) { return Millimetres(static_cast<double>(v)); }
constexpr Metres operator""_m(long double v) { return Metres(static_cast<double>(v)); }
constexpr Radians operator""_rad(long double v) { return Radians(static_cast<double>(v)); }
}  // namespace literals

// device time [us], 64-bit: never wraps in practice (584 000 years)
using TimeUs = std::uint64_t;

// quadrature counts as accumulated on the device: a 32-bit value that wraps mod 2^32.
// Deltas between two readings are exact as long as fewer than 2^31 counts pass between them.
struct Counts {
  std::int32_t raw{0};
  constexpr Counts() = default;
  constexpr explicit Counts(std::int32_t r) : raw(r) {}
  constexpr bool operator==(const Counts&) const = default;
};

// wrap-safe difference b - a (unsigned subtraction, then reinterpret as signed)
constexpr std::int32_t count_delta(Counts a, Counts b) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(b.raw) - static_cast<std::uint32_t>(a.raw));
}

// wrap-safe advance a + d
constexpr Counts count_add(Counts a, std::int32_t d) {
  return Counts(static_cast<std::int32_t>(static_cast<std::uint32_t>(a.raw) + static_cast<std::uint32_t>(d)));
}

}  // namespace cathlab
