// stm32f205 — the registers the bench board uses, from RM0033 Rev 9 (STM32F205/207/215/217
// reference manual), restricted to what qemu 7.2's netduino2 machine emulates: USART1
// (hw/char/stm32f2xx_usart.c), TIM2 (hw/timer/stm32f2xx_timer.c) and the core's SysTick.
#pragma once

#include <cstdint>

#include "cortex_m.h"

namespace f205 {

using cm::reg;

// RCC — RM0033 §5.3: APB1ENR TIM2EN bit0; APB2ENR USART1EN bit4 (qemu ignores these; kept for the real part)
constexpr std::uint32_t RCC_APB1ENR = 0x40023840;
constexpr std::uint32_t RCC_APB2ENR = 0x40023844;

// TIM2 — RM0033 §14.4 (32-bit general-purpose timer)
constexpr std::uint32_t TIM2 = 0x40000000;
constexpr std::uint32_t TIM_CR1 = 0x00, TIM_EGR = 0x14, TIM_CNT = 0x24, TIM_PSC = 0x28, TIM_ARR = 0x2C;

// USART1 — RM0033 §24.6 (same layout as the F4's)
constexpr std::uint32_t USART1 = 0x40011000;
constexpr std::uint32_t USART_SR = USART1 + 0x00;   // ORE bit3, RXNE bit5, TXE bit7
constexpr std::uint32_t USART_DR = USART1 + 0x04;
constexpr std::uint32_t USART_BRR = USART1 + 0x08;
constexpr std::uint32_t USART_CR1 = USART1 + 0x0C;  // RE bit2, TE bit3, RXNEIE bit5, UE bit13

// interrupt numbers — RM0033 §9.1.2 Table 20
constexpr unsigned IRQ_USART1 = 37;
constexpr unsigned kIrqCount = 81;  // up to HASH_RNG (80)

}  // namespace f205
