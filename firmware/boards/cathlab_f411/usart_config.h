// usart_config — the values the box writes to USART1's BRR / CR1 / CR2 / CR3, computed without
// touching a register, so that the host's tests see the line exactly as the board sets it up
// (tests/firmware/box_uart_test.cpp checks it against the host's default port settings).
// Register fields: RM0383 §19.6.
#pragma once

#include <cstdint>

namespace f411 {

struct UsartConfig {
  std::uint32_t brr;  // DIV_Mantissa 15:4, DIV_Fraction 3:0
  std::uint32_t cr1;  // OVER8 15, UE 13, M 12 (word length), PCE 10 (parity), RXNEIE 5, TE 3, RE 2
  std::uint32_t cr2;  // STOP 13:12 (00 = 1 stop bit)
  std::uint32_t cr3;  // CTSE 9, RTSE 8 (flow control), DMAT 7
};

// 8 data bits, no parity, 1 stop bit, oversampling 16, no flow control; rx by RXNE interrupt,
// tx by DMA. With OVER8 = 0, BRR read as a 12.4 fixed-point number is USARTDIV and
// baud = f_pclk / (16 · USARTDIV) (RM0383 §19.3.4), so BRR = f_pclk / baud, rounded to nearest.
constexpr UsartConfig usart_8n1(std::uint32_t pclk_hz, std::uint32_t baud) {
  return {(pclk_hz + baud / 2u) / baud,
          (1u << 13) | (1u << 5) | (1u << 3) | (1u << 2),
          0u,
          1u << 7};
}

}  // namespace f411
