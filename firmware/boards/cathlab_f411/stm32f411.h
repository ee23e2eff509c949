// stm32f411 — the registers this board uses, from RM0383 Rev 3 (STM32F411xC/E reference manual).
// Addresses: RM0383 §2.3 Table 1 (memory map); offsets and bits: the register-map section cited
// at each block. Only what the firmware touches is defined.
#pragma once

#include <cstdint>

#include "cortex_m.h"

namespace f411 {

using cm::reg;

// RCC — RM0383 §6.3
constexpr std::uint32_t RCC = 0x40023800;
constexpr std::uint32_t RCC_CR = RCC + 0x00;        // HSEON bit16, HSERDY bit17, PLLON bit24, PLLRDY bit25
constexpr std::uint32_t RCC_PLLCFGR = RCC + 0x04;   // PLLM 5:0, PLLN 14:6, PLLP 17:16 (0 = /2), PLLSRC bit22, PLLQ 27:24
constexpr std::uint32_t RCC_CFGR = RCC + 0x08;      // SW 1:0, SWS 3:2, HPRE 7:4, PPRE1 12:10, PPRE2 15:13
constexpr std::uint32_t RCC_AHB1ENR = RCC + 0x30;   // GPIOAEN bit0, GPIOBEN bit1, GPIOCEN bit2, GPIOHEN bit7, DMA2EN bit22
constexpr std::uint32_t RCC_APB1ENR = RCC + 0x40;   // TIM2EN bit0, TIM3EN bit1, TIM4EN bit2, TIM5EN bit3, PWREN bit28
constexpr std::uint32_t RCC_APB2ENR = RCC + 0x44;   // USART1EN bit4, SYSCFGEN bit14
constexpr std::uint32_t RCC_CSR = RCC + 0x74;       // LSION bit0, LSIRDY bit1, RMVF bit24, IWDGRSTF bit29

// FLASH — RM0383 §3.8.1 FLASH_ACR: LATENCY 3:0, PRFTEN bit8, ICEN bit9, DCEN bit10
constexpr std::uint32_t FLASH_ACR = 0x40023C00;

// PWR — RM0383 §5.4.1 PWR_CR: VOS 15:14 (11 = scale 1, needed above 84 MHz)
constexpr std::uint32_t PWR_CR = 0x40007000;

// GPIO — RM0383 §8.4
constexpr std::uint32_t GPIOA = 0x40020000;
constexpr std::uint32_t GPIO_STRIDE = 0x400;         // GPIOB = +0x400, GPIOC = +0x800, GPIOH = +0x1C00
constexpr std::uint32_t GPIO_MODER = 0x00, GPIO_OTYPER = 0x04, GPIO_OSPEEDR = 0x08, GPIO_PUPDR = 0x0C;
constexpr std::uint32_t GPIO_IDR = 0x10, GPIO_BSRR = 0x18, GPIO_AFRL = 0x20, GPIO_AFRH = 0x24;

// general-purpose timers TIM2..TIM5 — RM0383 §13.4
constexpr std::uint32_t TIM2 = 0x40000000, TIM3 = 0x40000400, TIM4 = 0x40000800, TIM5 = 0x40000C00;
constexpr std::uint32_t TIM_CR1 = 0x00;    // CEN bit0, URS bit2, ARPE bit7
constexpr std::uint32_t TIM_SMCR = 0x08;   // SMS 2:0 (011 = encoder mode 3: count on both TI1 and TI2 edges)
constexpr std::uint32_t TIM_DIER = 0x0C;   // UIE bit0
constexpr std::uint32_t TIM_SR = 0x10;     // UIF bit0
constexpr std::uint32_t TIM_EGR = 0x14;    // UG bit0
constexpr std::uint32_t TIM_CCMR1 = 0x18;  // CC1S 1:0, IC1F 7:4, CC2S 9:8, IC2F 15:12
constexpr std::uint32_t TIM_CCER = 0x20;
constexpr std::uint32_t TIM_CNT = 0x24, TIM_PSC = 0x28, TIM_ARR = 0x2C;

// SYSCFG / EXTI — RM0383 §7.2.3 (EXTICR1) and §10.3
constexpr std::uint32_t SYSCFG_EXTICR1 = 0x40013808;  // EXTI0 3:0, EXTI1 7:4 (0001 = port B)
constexpr std::uint32_t EXTI = 0x40013C00;
constexpr std::uint32_t EXTI_IMR = EXTI + 0x00, EXTI_RTSR = EXTI + 0x08, EXTI_PR = EXTI + 0x14;

// USART1 — RM0383 §19.6
constexpr std::uint32_t USART1 = 0x40011000;
constexpr std::uint32_t USART_SR = USART1 + 0x00;   // FE bit1, NF bit2, ORE bit3, RXNE bit5, TC bit6, TXE bit7
constexpr std::uint32_t USART_DR = USART1 + 0x04;
constexpr std::uint32_t USART_BRR = USART1 + 0x08;  // mantissa 15:4, fraction 3:0 (oversampling 16)
constexpr std::uint32_t USART_CR1 = USART1 + 0x0C;  // RE bit2, TE bit3, RXNEIE bit5, UE bit13
constexpr std::uint32_t USART_CR2 = USART1 + 0x10;  // STOP bits 13:12
constexpr std::uint32_t USART_CR3 = USART1 + 0x14;  // EIE bit0, DMAT bit7

// DMA2 — RM0383 §9.5; USART1_TX is stream 7 channel 4 (§9.3.3 Table 28)
constexpr std::uint32_t DMA2 = 0x40026400;
constexpr std::uint32_t DMA_HISR = DMA2 + 0x04, DMA_HIFCR = DMA2 + 0x0C;  // stream 7 flags: FEIF 22, DMEIF 24, TEIF 25, HTIF 26, TCIF 27
constexpr std::uint32_t DMA_S7 = DMA2 + 0x10 + 0x18 * 7;
constexpr std::uint32_t DMA_SxCR = 0x00;   // EN bit0, TCIE bit4, DIR 7:6 (01 = mem->periph), MINC bit10, PL 17:16, CHSEL 27:25
constexpr std::uint32_t DMA_SxNDTR = 0x04, DMA_SxPAR = 0x08, DMA_SxM0AR = 0x0C;

// IWDG — RM0383 §15.4: KR keys 0xCCCC start, 0x5555 unlock, 0xAAAA reload; PR /4 << PR; RLR 11:0
constexpr std::uint32_t IWDG_KR = 0x40003000, IWDG_PR = 0x40003004, IWDG_RLR = 0x40003008, IWDG_SR = 0x4000300C;

// 96-bit unique device id — RM0383 §24.2
constexpr std::uint32_t UID = 0x1FFF7A10;

// interrupt numbers — RM0383 §10.2 Table 37
constexpr unsigned IRQ_EXTI0 = 6, IRQ_EXTI1 = 7, IRQ_TIM3 = 29, IRQ_USART1 = 37, IRQ_DMA2_STREAM7 = 70;
constexpr unsigned kIrqCount = 86;  // up to SPI5 (85)

}  // namespace f411
