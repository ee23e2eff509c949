// startup — reset handler for both boards: copy .data, zero .bss, run static constructors,
// call main. The vector table is the board's (its interrupt list differs per part); it names
// cm_reset_handler as entry 1. Symbols come from the board's linker script.
#include <cstdint>

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void board_early_init();  // clocks and flash wait states, before any C++ runs

[[noreturn]] void cm_reset_handler() {
  board_early_init();
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (auto p = __preinit_array_start; p < __preinit_array_end; ++p) (*p)();
  for (auto p = __init_array_start; p < __init_array_end; ++p) (*p)();
  main();
  for (;;) {
  }
}

// newlib-nano/nosys pulls these in for static destructors and abort paths; the firmware never
// exits, so they do nothing
void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
}
