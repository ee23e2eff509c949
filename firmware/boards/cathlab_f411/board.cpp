// cathlab_f411 — the trainer box's controller: STM32F411CEU6 at 96 MHz (firmware/README.md).
//
// What runs where (interrupt priority, upper nibble, lower = more urgent):
//   0  TIM3 update       sampling tick: reads TIM4 (time), TIM2/TIM5 (encoders), index latches,
//                        pedals, and calls the logic's tick handler; EXTI0/1 index pulses latch
//                        TIM2/TIM5 at the same priority, so neither preempts the other
//   2  USART1            rx bytes into a ring (overrun and framing errors counted)
//   3  DMA2 stream 7     tx ring -> USART1 DR, one contiguous chunk per transfer
// The main loop masks only priorities >= 3 (BASEPRI) when it touches the tx ring, so nothing in
// the firmware ever delays the sampling tick beyond the core's interrupt latency.
// Pins, clocks and encoder resolution come from pinmap.json (-> generated pinmap.h).
#include <cstddef>
#include <cstdint>

#include "cathlab_fw/app.hpp"
#include "cathlab_fw/board.h"
#include "cathlab_fw/spsc.hpp"
#include "cathlab_fw/time_extend.hpp"
#include "cortex_m.h"
#include "pinmap.h"
#include "stm32f411.h"
#include "usart_config.h"
#include "vectors.h"

namespace {

using namespace f411;
using pinmap::Pin;

constexpr std::uint8_t kPrioTick = 0x00, kPrioIndex = 0x00, kPrioUart = 0x20, kPrioDma = 0x30;

constexpr UsartConfig kUsart = usart_8n1(pinmap::kApb2Hz, pinmap::kBaud);
static_assert(kUsart.brr >= 16u, "USART1: DIV_Mantissa must be at least 1 (RM0383 §19.6.3)");

// ---- gpio ----
std::uint32_t port_base(const Pin& p) { return GPIOA + GPIO_STRIDE * p.port; }

void pin_setup(const Pin& p, std::uint32_t mode, std::uint32_t pull, std::uint32_t speed = 0) {
  const std::uint32_t b = port_base(p);
  const std::uint32_t s2 = 2u * p.num;
  reg(b + GPIO_MODER) = (reg(b + GPIO_MODER) & ~(3u << s2)) | (mode << s2);        // 00 in, 01 out, 10 af
  reg(b + GPIO_PUPDR) = (reg(b + GPIO_PUPDR) & ~(3u << s2)) | (pull << s2);        // 00 none, 01 up
  reg(b + GPIO_OSPEEDR) = (reg(b + GPIO_OSPEEDR) & ~(3u << s2)) | (speed << s2);   // 00 low .. 10 fast
  if (p.af >= 0) {
    const std::uint32_t afr = p.num < 8 ? GPIO_AFRL : GPIO_AFRH;
    const std::uint32_t s4 = 4u * (p.num % 8u);
    reg(b + afr) = (reg(b + afr) & ~(0xFu << s4)) | (static_cast<std::uint32_t>(p.af) << s4);
  }
}
constexpr std::uint32_t kIn = 0, kOut = 1, kAf = 2, kNoPull = 0, kPullUp = 1, kFast = 2;

// the index handlers are EXTI0 and EXTI1, and EXTICR1 holds lines 0..3: the pin map must agree
static_assert(pinmap::ENC_INS_Z.num == 0 && pinmap::ENC_TW_Z.num == 1, "index pins must be on EXTI lines 0 and 1");
static_assert(pinmap::UART_TX.port == 0 && pinmap::UART_TX.num == 9 && pinmap::UART_RX.num == 10,
              "USART1 with DMA2 stream 7 is wired for PA9/PA10");

bool pin_low(const Pin& p) { return (reg(port_base(p) + GPIO_IDR) & (1u << p.num)) == 0; }
void pin_write(const Pin& p, bool high) { reg(port_base(p) + GPIO_BSRR) = high ? (1u << p.num) : (1u << (p.num + 16)); }

// ---- time base: TIM4 at 1 MHz, 16 bits, extended to 64 in the tick interrupt ----
cathlab::fw::TimeExtender<std::uint16_t> g_time;

std::uint64_t time_extend_isr() { return g_time.on_tick(static_cast<std::uint16_t>(reg(TIM4 + TIM_CNT))); }

// ---- sampling tick: TIM3 ----
cathlab::fw::TickHandler g_tick = nullptr;
void* g_tick_context = nullptr;
std::uint32_t g_period_running = 1000, g_period_armed = 1000;
volatile std::uint32_t g_period_requested = 1000;

// ---- index latches (EXTI0 / EXTI1 -> TIM2 / TIM5 counts) ----
volatile bool g_index[cathlab::fw::kAxes] = {};
volatile std::uint32_t g_index_raw[cathlab::fw::kAxes] = {};

// ---- uart ----
cathlab::fw::Spsc<std::uint8_t, 256> g_rx;
volatile std::uint32_t g_rx_errors = 0;
constexpr std::uint32_t kTxBytes = 1024;  // 3.4 ms of line time at 3 Mbaud
std::uint8_t g_tx[kTxBytes];
volatile std::uint32_t g_tx_head = 0;     // free-running, written by the main loop
volatile std::uint32_t g_tx_tail = 0;     // free-running, advanced when a DMA chunk completes
volatile std::uint32_t g_dma_len = 0;     // bytes of the chunk in flight (0 = idle)

bool g_watchdog_reset = false;

void dma_start_locked() {
  const std::uint32_t used = g_tx_head - g_tx_tail;
  if (g_dma_len != 0 || used == 0) return;
  const std::uint32_t at = g_tx_tail % kTxBytes;
  const std::uint32_t len = used < kTxBytes - at ? used : kTxBytes - at;  // contiguous part
  reg(DMA_HIFCR) = (1u << 22) | (0xFu << 24);                               // clear stream 7 flags
  reg(DMA_S7 + DMA_SxM0AR) = reinterpret_cast<std::uint32_t>(&g_tx[at]);
  reg(DMA_S7 + DMA_SxNDTR) = len;
  g_dma_len = len;
  reg(DMA_S7 + DMA_SxCR) = (4u << 25) | (2u << 16) | (1u << 10) | (1u << 6) | (1u << 4) | 1u;
}

}  // namespace

// ---- interrupt handlers ----
extern "C" void TIM3_IRQHandler() {
  reg(TIM3 + TIM_SR) = ~1u;  // clear UIF (rc_w0)
  const std::uint64_t t = time_extend_isr();
  const std::uint32_t ended = g_period_running;
  g_period_running = g_period_armed;  // loaded into the shadow register at this update
  const std::uint32_t req = g_period_requested;
  if (req != g_period_armed) {
    reg(TIM3 + TIM_ARR) = req - 1u;     // preloaded (ARPE): runs from the next update on
    g_period_armed = req;
  }
  if (g_tick) g_tick(g_tick_context, t, ended);
}

extern "C" void EXTI0_IRQHandler() {
  const std::uint32_t raw = reg(TIM2 + TIM_CNT);
  reg(EXTI_PR) = 1u << 0;
  g_index_raw[cathlab::fw::kInsertion] = raw;
  g_index[cathlab::fw::kInsertion] = true;
}

extern "C" void EXTI1_IRQHandler() {
  const std::uint32_t raw = reg(TIM5 + TIM_CNT);
  reg(EXTI_PR) = 1u << 1;
  g_index_raw[cathlab::fw::kTwist] = raw;
  g_index[cathlab::fw::kTwist] = true;
}

extern "C" void USART1_IRQHandler() {
  const std::uint32_t sr = reg(USART_SR);
  if (sr & ((1u << 1) | (1u << 2) | (1u << 3))) g_rx_errors = g_rx_errors + 1;  // FE, NF, ORE
  if (sr & ((1u << 5) | (1u << 3))) {                            // RXNE (or ORE: DR read clears it)
    const auto b = static_cast<std::uint8_t>(reg(USART_DR));
    if (!g_rx.push(b)) g_rx_errors = g_rx_errors + 1;
  }
}

extern "C" void DMA2_Stream7_IRQHandler() {
  reg(DMA_HIFCR) = (1u << 22) | (0xFu << 24);
  g_tx_tail = g_tx_tail + g_dma_len;
  g_dma_len = 0;
  dma_start_locked();
}

extern "C" [[noreturn]] void default_handler() {
  // unexpected interrupt or fault: stop feeding, the watchdog resets the board and the next
  // boot reports STATUS_WATCHDOG_RESET
  for (;;) {
  }
}

// ---- clocks (RM0383 §6.2): 25 MHz HSE -> PLL -> 96 MHz; HSI 16 MHz with M = 16 if no crystal ----
extern "C" void board_early_init() {
  reg(RCC_APB1ENR) |= 1u << 28;                        // PWR
  reg(PWR_CR) |= 3u << 14;                             // VOS scale 1 (> 84 MHz)
  reg(RCC_CR) |= 1u << 16;                             // HSEON
  bool hse = false;
  for (std::uint32_t i = 0; i < 200000u && !hse; ++i) hse = (reg(RCC_CR) & (1u << 17)) != 0;
  const std::uint32_t m = hse ? pinmap::kPllM : 16u;   // 1 MHz PLL input either way
  reg(RCC_PLLCFGR) = (reg(RCC_PLLCFGR) & 0xF0000000u) |  // reserved bits keep their reset value
                     m | (pinmap::kPllN << 6) | (((pinmap::kPllP / 2u) - 1u) << 16) |
                     ((hse ? 1u : 0u) << 22) | (pinmap::kPllQ << 24);
  reg(RCC_CR) |= 1u << 24;                             // PLLON
  while ((reg(RCC_CR) & (1u << 25)) == 0) {
  }
  reg(FLASH_ACR) = pinmap::kFlashWaitStates | (1u << 8) | (1u << 9) | (1u << 10);  // 3 WS at 96 MHz, 3.3 V
  reg(RCC_CFGR) = 4u << 10;                            // AHB /1, APB1 /2 (48 MHz), APB2 /1 first,
  reg(RCC_CFGR) = (4u << 10) | 2u;                     // then SW = PLL
  while (((reg(RCC_CFGR) >> 2) & 3u) != 2u) {
  }
}

namespace {

void board_init() {
  g_watchdog_reset = (reg(RCC_CSR) & (1u << 29)) != 0;
  reg(RCC_CSR) |= 1u << 24;  // RMVF: clear the reset flags for the next boot

  reg(RCC_AHB1ENR) |= (1u << 0) | (1u << 1) | (1u << 2) | (1u << 7) | (1u << 22);  // GPIOA/B/C/H, DMA2
  reg(RCC_APB1ENR) |= (1u << 0) | (1u << 1) | (1u << 2) | (1u << 3);              // TIM2..TIM5
  reg(RCC_APB2ENR) |= (1u << 4) | (1u << 14);                                     // USART1, SYSCFG
  cm::dsb();  // a peripheral needs a few cycles after its clock enable (STM32F411 errata sheet)

  using namespace pinmap;
  pin_setup(ENC_INS_A, kAf, kNoPull);
  pin_setup(ENC_INS_B, kAf, kNoPull);
  pin_setup(ENC_TW_A, kAf, kNoPull);
  pin_setup(ENC_TW_B, kAf, kNoPull);
  pin_setup(ENC_INS_Z, kIn, kNoPull);
  pin_setup(ENC_TW_Z, kIn, kNoPull);
  pin_setup(PEDAL_FLUORO, kIn, kPullUp);
  pin_setup(PEDAL_CONTRAST, kIn, kPullUp);
  pin_setup(UART_TX, kAf, kNoPull, kFast);  // 3 Mbaud edges
  pin_setup(UART_RX, kAf, kPullUp);
  pin_write(LED_STATUS, true);  // active low: off
  pin_setup(LED_STATUS, kOut, kNoPull);

  // encoders: TIM2 and TIM5, 32-bit, encoder mode 3 (x4), input filter N = 8 at 96 MHz (RM0383 §13.3.16)
  for (std::uint32_t t : {TIM2, TIM5}) {
    reg(t + TIM_ARR) = 0xFFFFFFFFu;
    reg(t + TIM_CCMR1) = (1u << 0) | (3u << 4) | (1u << 8) | (3u << 12);
    reg(t + TIM_CCER) = 0;
    reg(t + TIM_SMCR) = 3u;
    reg(t + TIM_CR1) = 1u;
  }
  // index pulses: EXTI0/1 on the index pins' port, rising edge (RM0383 §10.2)
  reg(SYSCFG_EXTICR1) = (reg(SYSCFG_EXTICR1) & ~0xFFu) | (ENC_INS_Z.port << (4u * ENC_INS_Z.num)) |
                        (ENC_TW_Z.port << (4u * ENC_TW_Z.num));
  reg(EXTI_RTSR) |= (1u << ENC_INS_Z.num) | (1u << ENC_TW_Z.num);
  reg(EXTI_IMR) |= (1u << ENC_INS_Z.num) | (1u << ENC_TW_Z.num);
  cm::nvic_enable(IRQ_EXTI0, kPrioIndex);
  cm::nvic_enable(IRQ_EXTI1, kPrioIndex);

  // time base: TIM4 free-running at 1 MHz
  reg(TIM4 + TIM_PSC) = pinmap::kApb1TimerHz / 1000000u - 1u;
  reg(TIM4 + TIM_ARR) = 0xFFFFu;
  reg(TIM4 + TIM_EGR) = 1u;
  reg(TIM4 + TIM_CR1) = 1u;

  // USART1 at kBaud 8N1 (usart_config.h; 96 MHz / 3 Mbaud: BRR = 32, exact); UE last
  reg(USART_BRR) = kUsart.brr;
  reg(USART_CR2) = kUsart.cr2;
  reg(USART_CR3) = kUsart.cr3;
  reg(USART_CR1) = kUsart.cr1;
  reg(DMA_S7 + DMA_SxPAR) = USART_DR;
  cm::nvic_enable(IRQ_USART1, kPrioUart);
  cm::nvic_enable(IRQ_DMA2_STREAM7, kPrioDma);
}

void watchdog_start() {
  reg(IWDG_KR) = 0xCCCC;  // starts the LSI and the watchdog
  reg(IWDG_KR) = 0x5555;
  reg(IWDG_PR) = 0;       // /4: ~8 kHz from the ~32 kHz LSI
  reg(IWDG_RLR) = pinmap::kWatchdogTimeoutMs * 8u;
  while (reg(IWDG_SR) != 0) {
  }
  reg(IWDG_KR) = 0xAAAA;
}

const cathlab::fw::BoardInfo kInfo{pinmap::kBoard, 32,
                                   {pinmap::kInsertionCountsPerRev, pinmap::kTwistCountsPerRev}, false,
                                   pinmap::kInsertionWheelDiameterUm, pinmap::kTwistSleeveTeeth,
                                   pinmap::kTwistEncoderTeeth};

cathlab::fw::App g_app;

}  // namespace

// ---- board.h ----
const cathlab::fw::BoardInfo& board_info() { return kInfo; }
std::uint32_t board_device_uid() {
  std::uint32_t h = 2166136261u;  // FNV-1a over the 96-bit unique id
  for (std::uint32_t w = 0; w < 3; ++w) {
    const std::uint32_t v = reg(UID + 4u * w);
    for (int k = 0; k < 4; ++k) h = (h ^ ((v >> (8 * k)) & 0xFFu)) * 16777619u;
  }
  return h;
}
bool board_reset_was_watchdog() { return g_watchdog_reset; }

std::uint64_t board_time_us() {
  return g_time.now_us([] { return static_cast<std::uint16_t>(reg(TIM4 + TIM_CNT)); });
}

void board_sample_timer_start(std::uint32_t period_us, cathlab::fw::TickHandler handler, void* context) {
  g_tick = handler;
  g_tick_context = context;
  g_period_running = g_period_armed = period_us;
  g_period_requested = period_us;
  reg(TIM3 + TIM_PSC) = pinmap::kApb1TimerHz / 1000000u - 1u;
  reg(TIM3 + TIM_ARR) = period_us - 1u;
  reg(TIM3 + TIM_CR1) = (1u << 7) | (1u << 2);  // ARPE, URS
  reg(TIM3 + TIM_EGR) = 1u;                     // load PSC and ARR
  reg(TIM3 + TIM_SR) = 0;
  reg(TIM3 + TIM_DIER) = 1u;
  cm::nvic_enable(IRQ_TIM3, kPrioTick);
  reg(TIM3 + TIM_CR1) |= 1u;
}
void board_sample_timer_set_period(std::uint32_t period_us) { g_period_requested = period_us; }

std::uint32_t board_encoder_raw(cathlab::fw::Axis axis) {
  return reg((axis == cathlab::fw::kInsertion ? TIM2 : TIM5) + TIM_CNT);
}
bool board_index_take(cathlab::fw::Axis axis, std::uint32_t* raw_at_index) {
  if (!g_index[axis]) return false;
  *raw_at_index = g_index_raw[axis];
  g_index[axis] = false;
  return true;
}
std::uint32_t board_inputs_raw() {
  std::uint32_t in = 0;
  if (pin_low(pinmap::PEDAL_FLUORO)) in |= cathlab_rig_InputBit_INPUT_PEDAL_FLUORO;
  if (pin_low(pinmap::PEDAL_CONTRAST)) in |= cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST;
  return in;
}

std::size_t board_uart_read(std::uint8_t* buf, std::size_t cap) {
  std::size_t n = 0;
  while (n < cap && g_rx.pop(buf[n])) ++n;
  return n;
}
std::size_t board_uart_tx_free() { return kTxBytes - (g_tx_head - g_tx_tail); }
void board_uart_write(const std::uint8_t* data, std::size_t n) {
  std::uint32_t h = g_tx_head;
  for (std::size_t i = 0; i < n; ++i) g_tx[(h + i) % kTxBytes] = data[i];
  cm::dsb();
  const std::uint32_t saved = cm::get_basepri();
  cm::set_basepri(kPrioDma);  // the dma interrupt also starts chunks; the tick keeps running
  g_tx_head = h + static_cast<std::uint32_t>(n);
  dma_start_locked();
  cm::set_basepri(saved);
}
std::uint32_t board_uart_take_errors() {
  // single 32-bit load + subtract: the counter only grows
  static std::uint32_t seen = 0;
  const std::uint32_t now = g_rx_errors;
  const std::uint32_t d = now - seen;
  seen = now;
  return d;
}

void board_watchdog_feed() { reg(IWDG_KR) = 0xAAAA; }
void board_status_led(bool on) { pin_write(pinmap::LED_STATUS, !on); }

int main() {
  board_init();
  g_app.init();
  watchdog_start();
  for (;;) {
    g_app.poll();
    cm::idle([] { return !g_app.idle() || !g_rx.empty(); });
  }
}

// vector table: RM0383 §10.2 Table 37
extern "C" __attribute__((section(".isr_vector"), used)) const cm::VectorTable<kIrqCount> g_vectors =
    cm::make_vectors<kIrqCount>(default_handler, {
        cm::Slot{cm::kExcHardFault, default_handler},
        cm::Slot{cm::irq(IRQ_EXTI0), EXTI0_IRQHandler},
        cm::Slot{cm::irq(IRQ_EXTI1), EXTI1_IRQHandler},
        cm::Slot{cm::irq(IRQ_TIM3), TIM3_IRQHandler},
        cm::Slot{cm::irq(IRQ_USART1), USART1_IRQHandler},
        cm::Slot{cm::irq(IRQ_DMA2_STREAM7), DMA2_Stream7_IRQHandler},
    });
