// SerialPort: libserialport for the USB-UART bridge of the real box.
#include <libserialport.h>
#include <unistd.h>

#include "cathlab/rig/port.hpp"

namespace cathlab::rig {
namespace {

std::string sp_error_text() {
  char* m = sp_last_error_message();
  std::string s = m != nullptr ? m : "unknown error";
  sp_free_error_message(m);
  return s;
}

sp_port* as_port(void* p) { return static_cast<sp_port*>(p); }

const char* bridge_of(int vid, int pid) {
  for (const auto& b : kRigBridges) {
    if (b.vid == vid && b.pid == pid) return b.bridge;
  }
  return nullptr;
}

}  // namespace

SerialPort::SerialPort(const std::string& name, int baud) : NamedPort(name) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name.c_str(), &p) != SP_OK) throw PortError(name + ": " + sp_error_text());
  if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string e = sp_error_text();
    sp_free_port(p);
    throw PortError(name + ": open failed: " + e);
  }
  const bool ok = sp_set_baudrate(p, baud) == SP_OK && sp_set_bits(p, 8) == SP_OK &&
                  sp_set_parity(p, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(p, 1) == SP_OK &&
                  sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) == SP_OK;
  if (!ok) {
    const std::string e = sp_error_text();
    sp_close(p);
    sp_free_port(p);
    throw PortError(name + ": cannot set " + std::to_string(baud) + " 8N1: " + e);
  }
  port_ = p;
}

SerialPort::~SerialPort() {
  if (port_ != nullptr) {
    sp_close(as_port(port_));
    sp_free_port(as_port(port_));
  }
}

IoResult SerialPort::read(std::uint8_t* buf, std::size_t cap, int timeout_ms) {
  const int r = sp_blocking_read_next(as_port(port_), buf, cap, static_cast<unsigned>(timeout_ms));
  if (r > 0) return {IoStatus::kOk, static_cast<std::size_t>(r)};
  if (r == 0) {
    // a pulled bridge may just go quiet: its device node disappearing is the tell
    if (::access(name_.c_str(), F_OK) != 0) {
      error_ = "device node gone (unplugged)";
      return {IoStatus::kClosed, 0};
    }
    return {IoStatus::kTimeout, 0};
  }
  // a USB bridge that was pulled shows up as a failing read
  error_ = sp_error_text();
  return {IoStatus::kClosed, 0};
}

IoResult SerialPort::write(const std::uint8_t* data, std::size_t n, int timeout_ms) {
  const int r = sp_blocking_write(as_port(port_), data, n, static_cast<unsigned>(timeout_ms));
  if (r < 0) {
    error_ = sp_error_text();
    return {IoStatus::kClosed, 0};
  }
  const auto done = static_cast<std::size_t>(r);
  return {done == n ? IoStatus::kOk : IoStatus::kTimeout, done};
}

void SerialPort::flush_input() { sp_flush(as_port(port_), SP_BUF_INPUT); }

std::vector<PortInfo> list_serial_ports() {
  std::vector<PortInfo> out;
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK) return out;
  for (sp_port** p = list; *p != nullptr; ++p) {
    PortInfo info;
    info.name = sp_get_port_name(*p);
    const char* d = sp_get_port_description(*p);
    info.description = d != nullptr ? d : "";
    if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
      int vid = -1;
      int pid = -1;
      if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
        info.usb_vid = vid;
        info.usb_pid = pid;
        info.bridge = bridge_of(vid, pid);
      }
      const char* s = sp_get_port_usb_serial(*p);
      info.usb_serial = s != nullptr ? s : "";
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(list);
  return out;
}

std::vector<PortInfo> find_rig_ports() {
  std::vector<PortInfo> out;
  for (auto& p : list_serial_ports()) {
    if (p.bridge != nullptr) out.push_back(std::move(p));
  }
  return out;
}

bool serial_port_known(const std::string& name) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name.c_str(), &p) != SP_OK) return false;
  sp_free_port(p);
  return true;
}

}  // namespace cathlab::rig
