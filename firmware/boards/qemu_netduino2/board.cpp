// qemu_netduino2 — the bench target: STM32F205 as qemu 7.2's `netduino2` machine emulates it.
//
// qemu emulates the core (SysTick included), USART1 and the TIM2 counter, but neither timer
// encoder mode nor GPIO inputs, so this board's encoder source is the logic's BenchEncoder
// (BoardInfo.bench_encoder), moved by HostCommand.bench_motion over the rx line.
//   SysTick        sampling tick (processor clock), reload armed by the tick itself
//   TIM2           device time: 32-bit counter at 1 MHz, extended to 64 bits in the tick
//   USART1         serial0 of qemu (-serial / -chardev): rx by RXNE interrupt into a 4 KiB ring; tx
//                  polled, since qemu's model sends each DR write at once and raises no TXE
//                  interrupt (so there is no tx ring to overflow). Polled tx stalls the main loop
//                  while the host is not reading the pty, and rx keeps arriving meanwhile: with a
//                  256-byte ring the bench test's ~600-byte command burst overflowed it (seen as
//                  STATUS_UART_OVERRUN), so the ring holds any burst the test sends.
// The main loop polls instead of sleeping in WFI: under qemu 7.2 with -icount sleep=off, a WFI
// lets qemu warp the virtual clock and SysTick then fired every other period (TIM2 measured
// dt = 2 x period at every rate). Polling keeps virtual time tied to executed instructions.
// No IWDG model: feeding does nothing. Faults end qemu through semihosting with exit code 1,
// so a crashing image fails the bench test at once instead of timing it out.
// Clocks as qemu models them: processor (SysTick) clock kCpuHz, timer input clock kTimerHz.
#include <cstddef>
#include <cstdint>

#include "bench_info.h"
#include "cathlab_fw/app.hpp"
#include "cathlab_fw/board.h"
#include "cathlab_fw/spsc.hpp"
#include "cathlab_fw/time_extend.hpp"
#include "cortex_m.h"
#include "semihosting.h"
#include "stm32f205.h"
#include "vectors.h"

namespace {

using namespace f205;

constexpr std::uint32_t kCpuHz = 120000000;      // netduino2's SYSCLK in qemu (and the F205's maximum)
constexpr std::uint32_t kTimerHz = 1000000000;   // qemu's stm32f2xx timer counts at 1 GHz before PSC
constexpr std::uint8_t kPrioTick = 0x00, kPrioUart = 0x20;

// ---- time: TIM2 at 1 MHz, extended to 64 bits ----
cathlab::fw::TimeExtender<std::uint32_t> g_time;

std::uint64_t time_extend_isr() { return g_time.on_tick(reg(TIM2 + TIM_CNT)); }

cathlab::fw::TickHandler g_tick = nullptr;
void* g_tick_context = nullptr;
std::uint32_t g_period_running = 1000, g_period_armed = 1000;
volatile std::uint32_t g_period_requested = 1000;

cathlab::fw::Spsc<std::uint8_t, 4096> g_rx;
volatile std::uint32_t g_rx_errors = 0;

cathlab::fw::App g_app;

const cathlab::fw::BoardInfo kInfo{bench_info::kBoardId, bench_info::kCounterBits,
                                   {bench_info::kInsertionCountsPerRev, bench_info::kTwistCountsPerRev}, true,
                                   bench_info::kInsertionWheelDiameterUm, bench_info::kTwistSleeveTeeth,
                                   bench_info::kTwistEncoderTeeth};

}  // namespace

extern "C" void SysTick_Handler() {
  const std::uint64_t t = time_extend_isr();
  const std::uint32_t ended = g_period_running;
  g_period_running = g_period_armed;  // SysTick reloads LOAD at each wrap (ARMv7-M B3.3.1)
  const std::uint32_t req = g_period_requested;
  if (req != g_period_armed) {
    cm::reg(cm::kSysTickLoad) = req * (kCpuHz / 1000000u) - 1u;
    g_period_armed = req;
  }
  if (g_tick) g_tick(g_tick_context, t, ended);
}

extern "C" void USART1_IRQHandler() {
  const std::uint32_t sr = reg(USART_SR);
  if (sr & (1u << 3)) g_rx_errors = g_rx_errors + 1;
  if (sr & ((1u << 5) | (1u << 3))) {
    const auto b = static_cast<std::uint8_t>(reg(USART_DR));
    if (!g_rx.push(b)) g_rx_errors = g_rx_errors + 1;
  }
}

extern "C" [[noreturn]] void fault_handler() { cm::semihosting_exit(false); }

extern "C" void board_early_init() {}  // qemu starts at SYSCLK with no PLL to program

namespace {

void board_init() {
  reg(RCC_APB1ENR) |= 1u << 0;
  reg(RCC_APB2ENR) |= 1u << 4;
  // TIM2 free-running at 1 MHz
  reg(TIM2 + TIM_PSC) = kTimerHz / 1000000u - 1u;
  reg(TIM2 + TIM_ARR) = 0xFFFFFFFFu;
  reg(TIM2 + TIM_EGR) = 1u;
  reg(TIM2 + TIM_CR1) = 1u;
  g_time.start(reg(TIM2 + TIM_CNT));
  // USART1: 115200 at the real part's 60 MHz APB2 (qemu ignores the rate: bytes move at once)
  reg(USART_BRR) = 60000000u / 115200u;
  reg(USART_CR1) = (1u << 13) | (1u << 5) | (1u << 3) | (1u << 2);
  cm::nvic_enable(IRQ_USART1, kPrioUart);
}

}  // namespace

// ---- board.h ----
const cathlab::fw::BoardInfo& board_info() { return kInfo; }
std::uint32_t board_device_uid() { return 0x0E205u; }  // qemu maps no unique-id area
bool board_reset_was_watchdog() { return false; }

std::uint64_t board_time_us() {
  return g_time.now_us([] { return reg(TIM2 + TIM_CNT); });
}

void board_sample_timer_start(std::uint32_t period_us, cathlab::fw::TickHandler handler, void* context) {
  g_tick = handler;
  g_tick_context = context;
  g_period_running = g_period_armed = period_us;
  g_period_requested = period_us;
  cm::reg(cm::kScbShpr3) = (cm::reg(cm::kScbShpr3) & 0x00FFFFFFu) | (static_cast<std::uint32_t>(kPrioTick) << 24);
  cm::reg(cm::kSysTickLoad) = period_us * (kCpuHz / 1000000u) - 1u;
  cm::reg(cm::kSysTickVal) = 0;
  cm::reg(cm::kSysTickCtrl) = 7u;  // processor clock, interrupt, enable
}
void board_sample_timer_set_period(std::uint32_t period_us) { g_period_requested = period_us; }

// the bench encoder replaces these (BoardInfo.bench_encoder)
std::uint32_t board_encoder_raw(cathlab::fw::Axis) { return 0; }
bool board_index_take(cathlab::fw::Axis, std::uint32_t*) { return false; }
std::uint32_t board_inputs_raw() { return 0; }

std::size_t board_uart_read(std::uint8_t* buf, std::size_t cap) {
  std::size_t n = 0;
  while (n < cap && g_rx.pop(buf[n])) ++n;
  return n;
}
std::size_t board_uart_tx_free() { return 1u << 16; }  // synchronous: always room
void board_uart_write(const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    while ((reg(USART_SR) & (1u << 7)) == 0) {
    }
    reg(USART_DR) = data[i];
  }
}
std::uint32_t board_uart_take_errors() {
  static std::uint32_t seen = 0;
  const std::uint32_t now = g_rx_errors;
  const std::uint32_t d = now - seen;
  seen = now;
  return d;
}
void board_watchdog_feed() {}
void board_status_led(bool) {}

int main() {
  board_init();
  g_app.init();
  for (;;) {
    g_app.poll();
    // no WFI here (see the note at the top)
  }
}

// vector table: RM0033 §9.1.2 Table 20
extern "C" __attribute__((section(".isr_vector"), used)) const cm::VectorTable<kIrqCount> g_vectors =
    cm::make_vectors<kIrqCount>(fault_handler, {
        cm::Slot{cm::kExcSysTick, SysTick_Handler},
        cm::Slot{cm::irq(IRQ_USART1), USART1_IRQHandler},
    });
