// box_uart_test — the host at its default settings and a box built from this repository agree on
// the line: the register values the F411 board writes to USART1 (usart_config.h, the same
// function board.cpp calls, with the same generated pin map) are decoded here by the register
// definitions of RM0383 §19.6 into a line rate and a frame format, and compared with what the
// host opens: rig::kDefaultBaud, and the termios a pty gets from rig::open_port with a default
// PortSpec (speed, 8 data bits, no parity, 1 stop bit, no hardware flow control).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>

#include "cathlab/rig/box.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/pty.hpp"
#include "usart_config.h"

namespace {

// what a USART with these registers puts on the line (RM0383 §19.6.3 USART_BRR, §19.6.4 USART_CR1,
// §19.6.5 USART_CR2, §19.6.6 USART_CR3)
struct Line {
  double baud;
  int data_bits;
  bool parity;
  double stop_bits;
  bool rts_cts;
  bool tx, rx, enabled;
};

Line decode(const f411::UsartConfig& u, std::uint32_t pclk_hz) {
  Line l{};
  const bool over8 = (u.cr1 >> 15) & 1u;
  const std::uint32_t mantissa = (u.brr >> 4) & 0xFFFu;
  // with OVER8 = 1 the fraction's bit 3 is not used (must be kept cleared)
  const std::uint32_t fraction = over8 ? (u.brr & 0x7u) : (u.brr & 0xFu);
  const double usartdiv = mantissa + fraction / (over8 ? 8.0 : 16.0);
  l.baud = usartdiv > 0 ? pclk_hz / ((over8 ? 8.0 : 16.0) * usartdiv) : 0.0;
  const bool m9 = (u.cr1 >> 12) & 1u;   // word length: 0 = 8 bits, 1 = 9 bits (parity included)
  l.parity = (u.cr1 >> 10) & 1u;        // PCE: the parity bit takes the word's MSB
  l.data_bits = (m9 ? 9 : 8) - (l.parity ? 1 : 0);
  switch ((u.cr2 >> 12) & 3u) {
    case 0: l.stop_bits = 1.0; break;
    case 1: l.stop_bits = 0.5; break;
    case 2: l.stop_bits = 2.0; break;
    default: l.stop_bits = 1.5; break;
  }
  l.rts_cts = ((u.cr3 >> 8) & 3u) != 0;  // RTSE, CTSE
  l.enabled = (u.cr1 >> 13) & 1u;
  l.tx = (u.cr1 >> 3) & 1u;
  l.rx = (u.cr1 >> 2) & 1u;
  return l;
}

// share of the receiver's clock-deviation tolerance the divider may take: RM0383 §19.3.5 gives
// 3.75 % for 8-bit words, oversampling 16, DIV_Fraction 0; the rest is left for the crystal (or
// the ±1 % HSI) and the bridge's own clock. The 1 % split is this project's estimate.
constexpr double kDividerErrorBudget = 0.01;

TEST(BoxUart, DecoderReadsKnownRegisterValues) {
  // decode() itself: a 9-bit word with parity, 2 stop bits, RTS/CTS, oversampling 8 —
  // BRR 0x0341 at 16 MHz is USARTDIV 52.125 -> 16e6 / (8 · 52.125) = 38 369 baud
  const f411::UsartConfig u{0x0341u, (1u << 15) | (1u << 13) | (1u << 12) | (1u << 10) | (1u << 3), 2u << 12, 3u << 8};
  const Line l = decode(u, 16000000);
  EXPECT_NEAR(l.baud, 38369.3, 0.1);
  EXPECT_EQ(l.data_bits, 8);
  EXPECT_TRUE(l.parity);
  EXPECT_EQ(l.stop_bits, 2.0);
  EXPECT_TRUE(l.rts_cts);
  EXPECT_TRUE(l.tx);
  EXPECT_FALSE(l.rx);
  // and usart_8n1 rounds the divider to nearest: 16 MHz / 115 200 = 138.9 -> 139 (0.08 % slow)
  EXPECT_EQ(f411::usart_8n1(16000000, 115200).brr, 139u);
}

TEST(BoxUart, BoardLineRateAndFramingAreTheHostDefaults) {
  const f411::UsartConfig u = f411::usart_8n1(pinmap::kApb2Hz, pinmap::kBaud);
  const Line l = decode(u, pinmap::kApb2Hz);
  const double error = std::fabs(l.baud - cathlab::rig::kDefaultBaud) / cathlab::rig::kDefaultBaud;
  std::printf("box USART1: APB2 %u Hz, BRR %u -> %.0f baud, host default %d baud, divider error %.4f %%\n",
              pinmap::kApb2Hz, u.brr, l.baud, cathlab::rig::kDefaultBaud, 100.0 * error);
  EXPECT_LE(error, kDividerErrorBudget);
  EXPECT_EQ(l.data_bits, 8);
  EXPECT_FALSE(l.parity);
  EXPECT_EQ(l.stop_bits, 1.0);
  EXPECT_FALSE(l.rts_cts);
  EXPECT_TRUE(l.enabled && l.tx && l.rx);
  // a host still at the former 921 600 default would be far outside any tolerance
  EXPECT_GT(std::fabs(l.baud - 921600.0) / 921600.0, 0.5);
}

TEST(BoxUart, DefaultPortSpecOpensThePtyAtTheBoxLine) {
  cathlab::rig::Pty pty;
  cathlab::rig::PortSpec spec;  // the host's defaults; only the path is given
  spec.path = pty.slave_path();
  ASSERT_EQ(spec.baud, cathlab::rig::kDefaultBaud);
  auto port = cathlab::rig::open_port(spec);
  ASSERT_NE(port, nullptr);
  // the line settings belong to the tty, whichever descriptor reads them
  const int fd = ::open(pty.slave_path().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  termios t{};
  ASSERT_EQ(::tcgetattr(fd, &t), 0);
  ::close(fd);
  EXPECT_EQ(cfgetospeed(&t), static_cast<speed_t>(B3000000));
  EXPECT_EQ(cfgetispeed(&t), static_cast<speed_t>(B3000000));
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & PARENB, 0u);
  EXPECT_EQ(t.c_cflag & CSTOPB, 0u);
  EXPECT_EQ(t.c_cflag & CRTSCTS, 0u);
  // B3000000 is the box's rate (not only the default's): the board's line rate equals it exactly
  const Line l = decode(f411::usart_8n1(pinmap::kApb2Hz, pinmap::kBaud), pinmap::kApb2Hz);
  EXPECT_EQ(l.baud, 3000000.0);
}

}  // namespace
