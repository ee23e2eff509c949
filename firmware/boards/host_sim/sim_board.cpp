#include "cathlab_fw/sim_board.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace cathlab::fw::sim {
namespace {

thread_local SimBoard* t_board = nullptr;  // the board the App on this thread is running on

// sets the current board for the duration of one call into the App
class Current {
 public:
  explicit Current(SimBoard* b) : prev_(t_board) { t_board = b; }
  ~Current() { t_board = prev_; }
  Current(const Current&) = delete;
  Current& operator=(const Current&) = delete;

 private:
  SimBoard* prev_;
};

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

std::uint32_t raw32(std::int64_t v) { return static_cast<std::uint32_t>(static_cast<std::uint64_t>(v)); }

}  // namespace

// board.h on the current board (the free functions below forward here)
struct SimBoard::Impl {
  static SimBoard& b() {
    if (t_board == nullptr) {
      // a board function called outside SimBoard's methods: a bug of the caller, and the App
      // (built without exceptions) cannot unwind
      std::fputs("cathlab_fw_sim: board function called with no current SimBoard\n", stderr);
      std::abort();
    }
    return *t_board;
  }
  static const BoardInfo& info() { return b().info_; }
  static std::uint32_t uid() { return b().cfg_.device_uid; }
  static std::uint64_t time_us() { return b().now_us_; }
  static void timer_start(std::uint32_t p) { b().period_running_ = b().period_armed_ = b().period_requested_ = p; }
  static void timer_set(std::uint32_t p) { b().period_requested_ = p; }
  static std::uint32_t encoder_raw(Axis a) { return raw32(b().pos_[a]); }
  static bool index_take(Axis a, std::uint32_t* raw) {
    SimBoard& s = b();
    if (!s.index_[a]) return false;
    s.index_[a] = false;
    *raw = s.index_raw_[a];
    return true;
  }
  static std::uint32_t inputs() { return b().inputs_; }
  static std::size_t uart_read(std::uint8_t* buf, std::size_t cap) {
    auto& rx = b().rx_;
    std::size_t n = 0;
    for (; n < cap && !rx.empty(); ++n) {
      buf[n] = rx.front();
      rx.pop_front();
    }
    return n;
  }
  static std::size_t tx_free() { return b().tx_free_(); }
  static void tx_write(const std::uint8_t* d, std::size_t n) { b().tx_write_(d, n); }
  static std::uint32_t take_errors() {
    SimBoard& s = b();
    const std::uint32_t e = s.rx_errors_;
    s.rx_errors_ = 0;
    return e;
  }
};

void validate(const SimBoardConfig& c) {
  auto need = [](bool ok, const char* field, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SimBoardConfig.") + field + ": " + what);
  };
  need(!c.board_id.empty() && c.board_id.size() < sizeof(wire::DeviceInfo{}.board_id), "board_id",
       "must be 1..15 characters");
  need(c.counts_per_rev[kInsertion] > 0, "counts_per_rev[insertion]", "must be > 0");
  need(c.counts_per_rev[kTwist] > 0, "counts_per_rev[twist]", "must be > 0");
  need(c.rx_ring_bytes > 0, "rx_ring_bytes", "must be > 0");
  need((c.twist_sleeve_teeth == 0) == (c.twist_encoder_teeth == 0), "twist_sleeve_teeth",
       "and twist_encoder_teeth are both 0 (not reported) or both > 0");
}

SimBoard::SimBoard(SimBoardConfig cfg, TxFree tx_free, TxWrite tx_write)
    : cfg_(std::move(cfg)), tx_free_(std::move(tx_free)), tx_write_(std::move(tx_write)) {
  validate(cfg_);
  if (!tx_free_ || !tx_write_) throw std::invalid_argument("SimBoard: tx_free and tx_write are required");
  info_.board_id = cfg_.board_id.c_str();
  info_.counter_bits = 32;
  info_.counts_per_rev[kInsertion] = cfg_.counts_per_rev[kInsertion];
  info_.counts_per_rev[kTwist] = cfg_.counts_per_rev[kTwist];
  info_.bench_encoder = cfg_.bench_encoder;
  info_.insertion_wheel_diameter_um = cfg_.insertion_wheel_diameter_um;
  info_.twist_sleeve_teeth = cfg_.twist_sleeve_teeth;
  info_.twist_encoder_teeth = cfg_.twist_encoder_teeth;
}

SimBoard::~SimBoard() = default;

void SimBoard::power_on(std::uint64_t t_us) {
  for (int a = 0; a < kAxes; ++a) {
    pos_[a] = 0;
    index_[a] = false;
    index_raw_[a] = 0;
  }
  inputs_ = 0;
  rx_.clear();
  rx_errors_ = 0;
  now_us_ = last_tick_us_ = t_us;
  app_ = std::make_unique<App>();
  const Current cur(this);
  app_->init();
}

void SimBoard::receive(const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (rx_.size() >= cfg_.rx_ring_bytes) {
      ++rx_errors_;
      continue;
    }
    rx_.push_back(data[i]);
  }
}

void SimBoard::tick() {
  const std::uint64_t t = next_tick_us();
  last_tick_us_ = now_us_ = t;
  const std::uint32_t ended = period_running_;
  period_running_ = period_armed_;
  period_armed_ = period_requested_;
  const Current cur(this);
  app_->on_tick(t, ended);
}

void SimBoard::poll(std::uint64_t now_us) {
  if (now_us > now_us_) now_us_ = now_us;
  const Current cur(this);
  app_->poll();
}

void SimBoard::move(std::int64_t insertion_delta, std::int64_t twist_delta) {
  const std::int64_t d[kAxes] = {insertion_delta, twist_delta};
  for (int a = 0; a < kAxes; ++a) {
    const std::int64_t from = pos_[a];
    const std::int64_t to = from + d[a];
    const auto cpr = static_cast<std::int64_t>(cfg_.counts_per_rev[a]);
    // an index pulse when a multiple of counts_per_rev is crossed: the latch holds the counter
    // at that multiple (the last one passed, in the direction of motion)
    if (floor_div(to, cpr) != floor_div(from, cpr)) {
      const std::int64_t m = cpr * (d[a] > 0 ? floor_div(to, cpr) : floor_div(from, cpr));
      index_[a] = true;
      index_raw_[a] = raw32(m);
    }
    pos_[a] = to;
  }
}

}  // namespace cathlab::fw::sim

// ---- board.h on the current SimBoard ----
using cathlab::fw::sim::SimBoard;

const cathlab::fw::BoardInfo& board_info() { return SimBoard::Impl::info(); }
std::uint32_t board_device_uid() { return SimBoard::Impl::uid(); }
bool board_reset_was_watchdog() { return false; }
std::uint64_t board_time_us() { return SimBoard::Impl::time_us(); }
void board_sample_timer_start(std::uint32_t period_us, cathlab::fw::TickHandler, void*) {
  SimBoard::Impl::timer_start(period_us);
}
void board_sample_timer_set_period(std::uint32_t period_us) { SimBoard::Impl::timer_set(period_us); }
std::uint32_t board_encoder_raw(cathlab::fw::Axis axis) { return SimBoard::Impl::encoder_raw(axis); }
bool board_index_take(cathlab::fw::Axis axis, std::uint32_t* raw_at_index) {
  return SimBoard::Impl::index_take(axis, raw_at_index);
}
std::uint32_t board_inputs_raw() { return SimBoard::Impl::inputs(); }
std::size_t board_uart_read(std::uint8_t* buf, std::size_t cap) { return SimBoard::Impl::uart_read(buf, cap); }
std::size_t board_uart_tx_free() { return SimBoard::Impl::tx_free(); }
void board_uart_write(const std::uint8_t* data, std::size_t n) { SimBoard::Impl::tx_write(data, n); }
std::uint32_t board_uart_take_errors() { return SimBoard::Impl::take_errors(); }
void board_watchdog_feed() {}
void board_status_led(bool) {}
