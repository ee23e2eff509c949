#!/usr/bin/env python3
# make_seeds.py — writes the small seed corpora of the wire fuzz targets (frame, fw_command)
# from hand-encoded protobuf messages; the file targets' seeds are the example files.
# Run from the repo root: python3 tests/fuzz/make_seeds.py
import os, zlib, struct

def varint(v):
    out = bytearray()
    while True:
        b = v & 0x7F
        v >>= 7
        if v:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)

def zz(v):  # sint32 zigzag
    return (v << 1) ^ (v >> 31)

def field_varint(n, v): return varint(n << 3) + varint(v)
def field_msg(n, body): return varint((n << 3) | 2) + varint(len(body)) + body

def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1); out += block; block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(255); out += block; block = bytearray()
    out.append(len(block) + 1); out += block
    return bytes(out)

def frame(payload):
    return cobs(payload + struct.pack('<I', zlib.crc32(payload))) + b'\x00'

rig_frame = field_msg(1, field_varint(1, 7) + field_varint(2, 123456) + field_varint(3, zz(-40)) +
                      field_varint(4, zz(900)) + field_varint(5, 5) + field_varint(7, 1000))
info = field_msg(2, field_varint(1, 1) + field_msg(2, b'0.1.0') + field_msg(3, b'fake') + field_varint(4, 2000) +
                 field_varint(5, 4096) + field_varint(6, 1000) + field_varint(11, 1))
pong = field_msg(3, field_varint(1, 42) + field_varint(2, 99))
cmds = {
    'info': field_msg(1, b''), 'rate': field_msg(2, field_varint(1, 4000)), 'zero': field_msg(3, field_varint(1, 3)),
    'start': field_msg(4, b''), 'stop': field_msg(5, b''), 'ping': field_msg(6, field_varint(1, 7)),
    'clear': field_msg(7, b''),
    'bench': field_msg(8, field_varint(1, zz(100)) + field_varint(2, zz(-50)) + field_varint(3, 20) + field_varint(4, 1)),
}

def write(target, name, data):
    d = os.path.join('tests/fuzz/corpus', target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(data)

write('frame', 'device_stream', b'\x00' + frame(info) + frame(rig_frame) + frame(pong))
write('frame', 'host_commands', b'\x00' + b''.join(frame(c) for c in cmds.values()))
write('frame', 'corrupt_crc', b'\x00' + frame(rig_frame)[:-3] + b'\x55\x00' + frame(pong))
write('frame', 'idle_and_midframe', b'\x11\x22\x00\x00\x00' + frame(rig_frame))

# fw_command scripts: byte 0 board flags, then ops (see fw_command_fuzz.cpp)
def raw(b):  # op 0 with k+1 = len(b) (<= 64)
    return bytes([((len(b) - 1) << 2) | 0]) + b
def ticks(n): return bytes([((n - 1) << 2) | 1])
def cmd(payload): return bytes([(len(payload) << 2) | 2]) + payload
write('fw_command', 'start_stream_ticks', b'\x00' + cmd(cmds['start']) + ticks(10) + cmd(cmds['rate']) + ticks(20) +
      cmd(cmds['zero']) + cmd(cmds['ping']) + ticks(5) + cmd(cmds['stop']))
write('fw_command', 'bench_motion', b'\x01' + cmd(cmds['start']) + cmd(cmds['bench']) + ticks(30) + cmd(cmds['info']))
write('fw_command', 'raw_frames_tx_full', b'\x02' + raw(b'\x00' + frame(cmds['start'])) + ticks(16) +
      raw(b'\x00' + frame(cmds['clear'])) + b'\x03\x05\xfb\x05' + ticks(8))
write('fw_command', 'garbage', b'\x00' + raw(bytes(range(1, 40))) + cmd(cmds['rate'][:-1] + b'\x01') + ticks(3))
