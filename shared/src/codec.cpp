#include "cathlab/wire/codec.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

namespace cathlab::wire {
namespace {

template <class Msg>
std::size_t encode_pb(const pb_msgdesc_t* fields, const Msg& msg, std::uint8_t* out, std::size_t cap) {
  pb_ostream_t os = pb_ostream_from_buffer(out, cap);
  if (!pb_encode(&os, fields, &msg)) return 0;
  return os.bytes_written;
}

template <class Msg, std::size_t MaxPayload>
std::size_t encode_framed(const pb_msgdesc_t* fields, const Msg& msg, std::uint8_t* out, std::size_t cap) {
  std::uint8_t payload[MaxPayload];
  const std::size_t n = encode_pb(fields, msg, payload, sizeof payload);
  if (n == 0 && msg.which_body != 0) return 0;
  return frame_encode(payload, n, out, cap);
}

template <class Msg>
DecodeError decode_pb(const pb_msgdesc_t* fields, const std::uint8_t* data, std::size_t n, Msg& out) {
  pb_istream_t is = pb_istream_from_buffer(data, n);
  out = Msg{};
  if (!pb_decode(&is, fields, &out)) return DecodeError::kProtobuf;
  if (out.which_body == 0) return DecodeError::kNoBody;
  return DecodeError::kNone;
}

}  // namespace

std::size_t encode_payload(const DeviceMessage& msg, std::uint8_t* out, std::size_t cap) {
  return encode_pb(cathlab_rig_DeviceMessage_fields, msg, out, cap);
}
std::size_t encode_payload(const HostCommand& cmd, std::uint8_t* out, std::size_t cap) {
  return encode_pb(cathlab_rig_HostCommand_fields, cmd, out, cap);
}

std::size_t encode_device_message(const DeviceMessage& msg, std::uint8_t* out, std::size_t cap) {
  return encode_framed<DeviceMessage, kMaxDevicePayload>(cathlab_rig_DeviceMessage_fields, msg, out, cap);
}
std::size_t encode_host_command(const HostCommand& cmd, std::uint8_t* out, std::size_t cap) {
  return encode_framed<HostCommand, kMaxHostPayload>(cathlab_rig_HostCommand_fields, cmd, out, cap);
}

DecodeError decode_payload(const std::uint8_t* data, std::size_t n, DeviceMessage& out) {
  return decode_pb(cathlab_rig_DeviceMessage_fields, data, n, out);
}
DecodeError decode_payload(const std::uint8_t* data, std::size_t n, HostCommand& out) {
  return decode_pb(cathlab_rig_HostCommand_fields, data, n, out);
}

const char* decode_error_name(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "none";
    case DecodeError::kProtobuf: return "protobuf decode failed";
    case DecodeError::kNoBody: return "message has no body";
  }
  return "unknown";
}

}  // namespace cathlab::wire
