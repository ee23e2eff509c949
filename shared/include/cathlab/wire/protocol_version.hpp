// protocol_version — what a host accepts from a device's DeviceInfo.
#pragma once

#include <cstdint>

#include "rig.pb.h"

namespace cathlab::wire {

constexpr std::uint32_t kProtocolVersion = cathlab_rig_Protocol_PROTOCOL_VERSION;
// oldest device protocol this host still reads
constexpr std::uint32_t kMinProtocolVersion = 1;

enum class VersionCheck : std::uint8_t { kOk, kDeviceTooOld, kDeviceTooNew };

constexpr VersionCheck check_protocol_version(std::uint32_t device_version) {
  if (device_version < kMinProtocolVersion) return VersionCheck::kDeviceTooOld;
  if (device_version > kProtocolVersion) return VersionCheck::kDeviceTooNew;
  return VersionCheck::kOk;
}

constexpr const char* version_check_message(VersionCheck v) {
  switch (v) {
    case VersionCheck::kOk: return "protocol version ok";
    case VersionCheck::kDeviceTooOld: return "device protocol is older than this host supports: update the firmware";
    case VersionCheck::kDeviceTooNew: return "device protocol is newer than this host: update cathlab on the host";
  }
  return "unknown";
}

}  // namespace cathlab::wire
