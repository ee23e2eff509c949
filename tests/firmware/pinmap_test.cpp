// pinmap: the real target's one pin map (firmware/boards/cathlab_f411/pinmap.json) is consistent
// with the STM32F411's alternate-function table and with what board.cpp hard-wires, so a pin
// move in the json that the silicon cannot do fails here rather than on the bench.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <set>
#include <string>

namespace {

nlohmann::json load() {
  std::ifstream f(std::string(CATHLAB_SOURCE_DIR) + "/firmware/boards/cathlab_f411/pinmap.json");
  EXPECT_TRUE(f.good());
  return nlohmann::json::parse(f);
}

// DS10314 (STM32F411xC/E datasheet) Table 9, the alternate functions this firmware can use:
// function -> {pin -> AF}
const std::map<std::string, std::map<std::string, int>> kAf = {
    {"TIM2_CH1", {{"PA0", 1}, {"PA5", 1}, {"PA15", 1}}},
    {"TIM2_CH2", {{"PA1", 1}, {"PB3", 1}}},
    {"TIM5_CH1", {{"PA0", 2}}},
    {"TIM5_CH2", {{"PA1", 2}}},
    {"USART1_TX", {{"PA9", 7}, {"PA15", 7}, {"PB6", 7}}},
    {"USART1_RX", {{"PA10", 7}, {"PB3", 7}, {"PB7", 7}}},
    {"SWDIO", {{"PA13", 0}}},
    {"SWCLK", {{"PA14", 0}}},
};

const nlohmann::json& pin(const nlohmann::json& j, const std::string& signal) {
  for (const auto& p : j["pins"])
    if (p["signal"] == signal) return p;
  ADD_FAILURE() << "signal " << signal << " missing from pinmap.json";
  static const nlohmann::json none;
  return none;
}

}  // namespace

TEST(Pinmap, EveryPinOnceAndEveryAlternateFunctionExists) {
  const auto j = load();
  std::set<std::string> used;
  for (const auto& p : j["pins"]) {
    const std::string name = p["pin"], fn = p["function"], sig = p["signal"];
    EXPECT_TRUE(used.insert(name).second) << name << " used twice (" << sig << ")";
    const auto it = kAf.find(fn);
    if (it == kAf.end()) continue;  // GPIO, EXTI, oscillator
    const auto at = it->second.find(name);
    ASSERT_NE(at, it->second.end()) << sig << ": " << fn << " is not available on " << name;
    EXPECT_EQ(p["af"].get<int>(), at->second) << sig << ": wrong AF for " << fn << " on " << name;
  }
}

TEST(Pinmap, EncodersUseTheirTimersChannelPairAndIndexLines) {
  const auto j = load();
  const std::pair<const char*, const char*> axes[] = {{"insertion", "INS"}, {"twist", "TW"}};
  for (const auto& [axis, tag] : axes) {
    const std::string timer = j["encoders"][axis]["timer"];
    EXPECT_EQ(j["encoders"][axis]["counter_bits"].get<int>(), 32) << axis << ": TIM2/TIM5 are 32-bit";
    EXPECT_EQ(pin(j, std::string("ENC_") + tag + "_A")["function"], timer + "_CH1") << axis;
    EXPECT_EQ(pin(j, std::string("ENC_") + tag + "_B")["function"], timer + "_CH2") << axis;
    EXPECT_GT(j["encoders"][axis]["counts_per_rev"].get<int>(), 0);
    EXPECT_EQ(j["encoders"][axis]["counts_per_rev"].get<int>(), 4 * j["encoders"][axis]["ppr"].get<int>())
        << axis << ": x4 quadrature decoding";
  }
  // board.cpp has EXTI0 for the insertion index and EXTI1 for twist
  EXPECT_EQ(pin(j, "ENC_INS_Z")["function"], "EXTI0");
  EXPECT_EQ(pin(j, "ENC_TW_Z")["function"], "EXTI1");
  for (const char* z : {"ENC_INS_Z", "ENC_TW_Z"}) {
    const std::string p = pin(j, z)["pin"], fn = pin(j, z)["function"];
    EXPECT_EQ(p.substr(2), fn.substr(4)) << z << ": EXTI line n is pin n of some port";
  }
}

TEST(Pinmap, UartCrossesToTheBridgeAndPedalsAreInputs) {
  const auto j = load();
  EXPECT_EQ(pin(j, "UART_TX")["connects_to"], "bridge RXD");
  EXPECT_EQ(pin(j, "UART_RX")["connects_to"], "bridge TXD");
  EXPECT_EQ(j["uart"]["peripheral"], "USART1");
  // BRR = f_apb2 / baud must be exact (oversampling 16, no fraction)
  const long apb2 = j["clocks"]["apb2_hz"], baud = j["uart"]["baud"];
  EXPECT_EQ(apb2 % baud, 0) << "baud rate not exact";
  EXPECT_GE(baud, 921600);
  for (const char* s : {"PEDAL_FLUORO", "PEDAL_CONTRAST"}) {
    EXPECT_EQ(pin(j, s)["mode"], "input") << s;
    EXPECT_EQ(pin(j, s)["pull"], "up") << s;
  }
  EXPECT_EQ(pin(j, "PEDAL_FLUORO")["input_bit"], "INPUT_PEDAL_FLUORO");
  EXPECT_EQ(pin(j, "PEDAL_CONTRAST")["input_bit"], "INPUT_PEDAL_CONTRAST");
}
