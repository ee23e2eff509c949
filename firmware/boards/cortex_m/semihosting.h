// semihosting — the one call the firmware makes to a debugger or qemu: exit with a status.
// ARM semihosting v2: BKPT 0xAB, r0 = operation, r1 = argument. SYS_EXIT (0x18) with
// ADP_Stopped_ApplicationExit (0x20026) ends qemu with code 0, any other reason with 1.
// Only the bench image calls it (qemu runs with -semihosting); on a board without a debugger
// attached BKPT would lock up, so the real image never does.
#pragma once

#include <cstdint>

namespace cm {

constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kAdpApplicationExit = 0x20026;
constexpr std::uint32_t kAdpRunTimeErrorUnknown = 0x20023;

[[noreturn]] inline void semihosting_exit(bool ok) {
  register std::uint32_t r0 __asm("r0") = kSysExit;
  register std::uint32_t r1 __asm("r1") = ok ? kAdpApplicationExit : kAdpRunTimeErrorUnknown;
  __asm volatile("bkpt 0xAB" : : "r"(r0), "r"(r1) : "memory");
  for (;;) {
  }
}

}  // namespace cm
