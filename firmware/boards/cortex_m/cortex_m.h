// cortex_m — the few core registers (ARMv7-M Architecture Reference Manual, B3) both boards use,
// defined here because no vendor CMSIS is available. Register-level, header-only.
#pragma once

#include <cstdint>

namespace cm {

inline volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
inline volatile std::uint8_t& reg8(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint8_t*>(addr); }

// SysTick (ARMv7-M B3.3)
constexpr std::uint32_t kSysTickCtrl = 0xE000E010;   // ENABLE bit0, TICKINT bit1, CLKSOURCE bit2
constexpr std::uint32_t kSysTickLoad = 0xE000E014;
constexpr std::uint32_t kSysTickVal = 0xE000E018;
// NVIC (B3.4)
constexpr std::uint32_t kNvicIser = 0xE000E100;      // set-enable, 32 irqs per word
constexpr std::uint32_t kNvicIpr = 0xE000E400;       // priority, one byte per irq
// SCB (B3.2)
constexpr std::uint32_t kScbVtor = 0xE000ED08;
constexpr std::uint32_t kScbAircr = 0xE000ED0C;
constexpr std::uint32_t kScbShpr3 = 0xE000ED20;      // SysTick priority in bits 31:24

inline void nvic_enable(unsigned irq, std::uint8_t priority) {
  reg8(kNvicIpr + irq) = priority;
  reg(kNvicIser + 4u * (irq / 32u)) = 1u << (irq % 32u);
}

inline void irq_disable() { __asm volatile("cpsid i" ::: "memory"); }
inline void irq_enable() { __asm volatile("cpsie i" ::: "memory"); }
inline void wfi() { __asm volatile("wfi" ::: "memory"); }
inline void dsb() { __asm volatile("dsb" ::: "memory"); }
// mask interrupts of priority value >= level (level 0 = mask none); leaves priority 0 running
inline void set_basepri(std::uint32_t level) { __asm volatile("msr basepri, %0" ::"r"(level) : "memory"); }
inline std::uint32_t get_basepri() {
  std::uint32_t v;
  __asm volatile("mrs %0, basepri" : "=r"(v));
  return v;
}

// sleep until an interrupt unless there is work: the check runs with interrupts masked, and WFI
// still wakes on an interrupt that became pending in between (ARMv7-M B1.5.19)
template <class HasWork>
inline void idle(HasWork&& has_work) {
  irq_disable();
  if (!has_work()) wfi();
  irq_enable();
}

}  // namespace cm
