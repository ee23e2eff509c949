// vectors — builds a board's vector table at compile time (ARMv7-M B1.5.3): entry 0 the initial
// stack pointer, 1..15 the core exceptions, 16.. the part's interrupts. Unlisted entries go to
// the board's default handler.
#pragma once

#include <cstdint>

extern "C" {
extern std::uint32_t _estack;
[[noreturn]] void cm_reset_handler();
}

namespace cm {

using Handler = void (*)();

constexpr unsigned kExcHardFault = 3, kExcSysTick = 15;

template <unsigned Irqs>
struct VectorTable {
  const void* sp;
  Handler entry[15 + Irqs];  // entry[k - 1] is exception number k
};

struct Slot {
  unsigned exception;  // exception number: 1..15 core, 16 + irq for interrupts
  Handler handler;
};

template <unsigned Irqs, unsigned N>
constexpr VectorTable<Irqs> make_vectors(Handler fallback, const Slot (&slots)[N]) {
  VectorTable<Irqs> v{&_estack, {}};
  for (auto& e : v.entry) e = fallback;
  v.entry[0] = cm_reset_handler;
  for (const Slot& s : slots) v.entry[s.exception - 1] = s.handler;
  return v;
}

constexpr unsigned irq(unsigned n) { return 16 + n; }

}  // namespace cm
