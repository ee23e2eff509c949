#include "cathlab/wire/framing.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace cathlab::wire {
namespace {

constexpr std::size_t kMax = 96;
using Bytes = std::vector<std::uint8_t>;

Bytes frame(const Bytes& payload) {
  Bytes out(frame_max_encoded(payload.size()));
  const std::size_t n = frame_encode(payload.data(), payload.size(), out.data(), out.size());
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}

Bytes random_payload(std::mt19937& rng, std::size_t n) {
  Bytes p(n);
  for (auto& b : p) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
  return p;
}

struct Collector {
  Deframer<kMax> d;
  std::vector<Bytes> got;
  void feed(const Bytes& bytes) {
    d.feed(bytes.data(), bytes.size(), [&](const std::uint8_t* p, std::size_t n) { got.emplace_back(p, p + n); });
  }
};

TEST(Framing, RoundTripsRandomPayloads) {
  std::mt19937 rng(7);
  Collector c;
  c.feed({kDelimiter});
  std::vector<Bytes> sent;
  for (int i = 0; i < 500; ++i) {
    sent.push_back(random_payload(rng, rng() % (kMax + 1)));
    c.feed(frame(sent.back()));
  }
  EXPECT_EQ(c.got, sent);
  EXPECT_EQ(c.d.stats().errors(), 0u);
  EXPECT_EQ(c.d.stats().frames_ok, 500u);
}

TEST(Framing, FrameHasExactlyOneDelimiterAtTheEnd) {
  std::mt19937 rng(3);
  const Bytes f = frame(random_payload(rng, 60));
  for (std::size_t i = 0; i + 1 < f.size(); ++i) ASSERT_NE(f[i], 0);
  EXPECT_EQ(f.back(), 0);
  EXPECT_LE(f.size(), frame_max_encoded(60));
}

TEST(Framing, StreamStartingMidFrameIsCountedAndNextFrameDecodes) {
  const Bytes a = frame({1, 2, 3, 4, 5, 6, 7, 8});
  const Bytes b = frame({9, 10, 0, 11});
  Collector c;
  c.feed(Bytes(a.begin() + 3, a.end()));  // joined the line in the middle of a
  c.feed(b);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0], (Bytes{9, 10, 0, 11}));
  EXPECT_EQ(c.d.stats().mid_frame_start, 1u);
  EXPECT_EQ(c.d.last_error(), FrameError::kNone);
}

TEST(Framing, TruncatedFrameIsRejectedAndTheNextOneDecodes) {
  const Bytes a = frame({1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  const Bytes b = frame({42, 43});
  Collector c;
  c.feed({kDelimiter});
  Bytes cut(a.begin(), a.begin() + 6);
  cut.push_back(kDelimiter);  // the sender died mid-frame and the line delivered a delimiter
  c.feed(cut);
  c.feed(b);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0], (Bytes{42, 43}));
  EXPECT_EQ(c.d.stats().errors(), 1u);
  EXPECT_EQ(c.d.stats().crc + c.d.stats().cobs + c.d.stats().too_short, 1u);
}

TEST(Framing, EveryFlippedBitIsRejected) {
  const Bytes payload = {0x08, 0x96, 0x01, 0x10, 0x00, 0x18, 0x7F, 0x20, 0xFF, 0x01};
  const Bytes good = frame(payload);
  {  // control: the unflipped frame is accepted, so every rejection below is the flip's doing
    Collector c;
    c.feed({kDelimiter});
    c.feed(good);
    ASSERT_EQ(c.got.size(), 1u);
    ASSERT_EQ(c.got[0], payload);
    ASSERT_EQ(c.d.stats().errors(), 0u);
  }
  for (std::size_t i = 0; i + 1 < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes bad = good;
      bad[i] ^= static_cast<std::uint8_t>(1u << bit);
      Collector c;
      c.feed({kDelimiter});
      c.feed(bad);
      // a flip may turn a byte into 0x00, splitting the frame: still nothing corrupt may come out
      for (const auto& g : c.got) ASSERT_EQ(g, payload) << "corrupt frame accepted at byte " << i << " bit " << bit;
      ASSERT_TRUE(c.got.empty()) << "byte " << i << " bit " << bit;
      ASSERT_GE(c.d.stats().errors(), 1u) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(Framing, OversizeFrameIsCountedOnceAndDecoderResyncs) {
  Collector c;
  c.feed({kDelimiter});
  c.feed(Bytes(500, 0x55));  // no delimiter for far longer than any valid frame
  c.feed({kDelimiter});
  c.feed(frame({1, 2, 3}));
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0], (Bytes{1, 2, 3}));
  EXPECT_EQ(c.d.stats().oversize, 1u);
  EXPECT_EQ(c.d.stats().errors(), 1u);
}

TEST(Framing, LargestPayloadFitsAndOneMoreByteIsOversize) {
  std::mt19937 rng(11);
  Collector c;
  c.feed({kDelimiter});
  const Bytes max = random_payload(rng, kMax);
  c.feed(frame(max));
  ASSERT_EQ(c.got.size(), 1u);
  // a payload that encodes longer than the buffer: worst case, no zeros
  Bytes too_big(kMax + 260, 0x33);
  c.feed(frame(too_big));
  EXPECT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.d.stats().oversize, 1u);
}

TEST(Framing, ShortBlockAndBadCobsAreNamed) {
  Collector c;
  c.feed({kDelimiter});
  c.feed({0x03, 0x11, 0x22, kDelimiter});  // valid COBS of 2 bytes: shorter than the CRC
  EXPECT_EQ(c.d.stats().too_short, 1u);
  EXPECT_EQ(c.d.last_error(), FrameError::kTooShort);
  c.feed({0x09, 0x11, 0x22, kDelimiter});  // code points past the end
  EXPECT_EQ(c.d.stats().cobs, 1u);
  EXPECT_STREQ(frame_error_name(c.d.last_error()), "bad COBS");
  EXPECT_TRUE(c.got.empty());
}

TEST(Framing, IdleDelimitersAreNotErrors) {
  Collector c;
  c.feed({kDelimiter, kDelimiter, kDelimiter});
  c.feed(frame({5}));
  c.feed({kDelimiter, kDelimiter});
  EXPECT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.d.stats().errors(), 0u);
  EXPECT_EQ(c.d.stats().idle_delimiters, 4u);
}

TEST(Framing, RandomGarbageNeverYieldsAFrameAndGoodFramesAfterItDecode) {
  std::mt19937 rng(99);
  Collector c;
  Bytes garbage(200000);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  c.feed(garbage);
  // CRC-32 passes a random block with probability 2^-32: over ~800 candidate blocks, none
  EXPECT_TRUE(c.got.empty());
  EXPECT_GT(c.d.stats().errors(), 100u);
  c.feed({kDelimiter});
  const Bytes p = random_payload(rng, 40);
  c.feed(frame(p));
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0], p);
}

TEST(Framing, EncoderRefusesTooSmallBuffer) {
  Bytes payload(40, 7);
  std::uint8_t out[20];
  EXPECT_EQ(frame_encode(payload.data(), payload.size(), out, sizeof out), 0u);
}

}  // namespace
}  // namespace cathlab::wire
