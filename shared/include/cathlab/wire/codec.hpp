// codec — typed messages of proto/rig.proto <-> framed bytes.
//
// encode_*: protobuf-encode (nanopb) then frame (framing.hpp) into a caller buffer.
// MessageDecoder<Msg>: a deframer plus protobuf decoding and a check that the oneof body is
// set; only messages that pass all three reach the caller. Each failure is counted by name.
// No heap and no exceptions: the same code runs in the firmware and on the host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cathlab/wire/framing.hpp"
#include "rig.pb.h"

namespace cathlab::wire {

using DeviceMessage = cathlab_rig_DeviceMessage;
using HostCommand = cathlab_rig_HostCommand;
using RigFrame = cathlab_rig_RigFrame;
using DeviceInfo = cathlab_rig_DeviceInfo;

constexpr std::size_t kMaxDevicePayload = cathlab_rig_DeviceMessage_size;
constexpr std::size_t kMaxHostPayload = cathlab_rig_HostCommand_size;
constexpr std::size_t kMaxDeviceFrameBytes = frame_max_encoded(kMaxDevicePayload);
constexpr std::size_t kMaxHostFrameBytes = frame_max_encoded(kMaxHostPayload);

// encode + frame; return bytes written (delimiter included) or 0 if it did not fit
std::size_t encode_device_message(const DeviceMessage& msg, std::uint8_t* out, std::size_t cap);
std::size_t encode_host_command(const HostCommand& cmd, std::uint8_t* out, std::size_t cap);

// protobuf payload only (no framing) — used by tests against protoc, and by the framer
std::size_t encode_payload(const DeviceMessage& msg, std::uint8_t* out, std::size_t cap);
std::size_t encode_payload(const HostCommand& cmd, std::uint8_t* out, std::size_t cap);

enum class DecodeError : std::uint8_t { kNone = 0, kProtobuf, kNoBody };
const char* decode_error_name(DecodeError e);

// payload -> message; kNone only if protobuf decoding succeeded and a body is set
DecodeError decode_payload(const std::uint8_t* data, std::size_t n, DeviceMessage& out);
DecodeError decode_payload(const std::uint8_t* data, std::size_t n, HostCommand& out);

struct DecoderStats {
  DeframerStats frames;
  std::uint32_t messages_ok{0};
  std::uint32_t protobuf{0};
  std::uint32_t no_body{0};
  std::uint32_t errors() const { return frames.errors() + protobuf + no_body; }
};

// byte stream -> checked messages of type Msg (DeviceMessage on the host, HostCommand on the device)
template <class Msg, std::size_t MaxPayload>
class MessageDecoder {
 public:
  // feeds bytes; calls on_msg(const Msg&) for each good message
  template <class OnMsg>
  void feed(const std::uint8_t* data, std::size_t n, OnMsg&& on_msg) {
    for (std::size_t i = 0; i < n; ++i) {
      if (push(data[i])) on_msg(msg_);
    }
  }
  // feeds one byte; true when message() holds a new good message
  bool push(std::uint8_t b) {
    if (deframer_.push(b) != DeframerCore::Result::kFrame) return false;
    const DecodeError e = decode_payload(deframer_.payload(), deframer_.payload_size(), msg_);
    if (e == DecodeError::kProtobuf) { ++protobuf_; return false; }
    if (e == DecodeError::kNoBody) { ++no_body_; return false; }
    ++ok_;
    return true;
  }
  const Msg& message() const { return msg_; }
  DecoderStats stats() const { return DecoderStats{deframer_.stats(), ok_, protobuf_, no_body_}; }
  FrameError last_frame_error() const { return deframer_.last_error(); }
  void resync() { deframer_.resync(); }

 private:
  Deframer<MaxPayload> deframer_;
  Msg msg_{};
  std::uint32_t ok_{0};
  std::uint32_t protobuf_{0};
  std::uint32_t no_body_{0};
};

using DeviceMessageDecoder = MessageDecoder<DeviceMessage, kMaxDevicePayload>;
using HostCommandDecoder = MessageDecoder<HostCommand, kMaxHostPayload>;

}  // namespace cathlab::wire
