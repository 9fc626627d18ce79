#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_protocol_stream (fuzz/corpus/protocol_stream/).

Each seed is one byte that picks the harness's chunk sizes, then bytes as on the wire. The
frames come from this file's own COBS and CRC-16/CCITT-FALSE (spec/protocol.md), checked
against the spec's two test vectors. Usage: python3 fuzz/make_protocol_seeds.py [DIR]
"""
import os
import struct
import sys


def crc16_ccitt_false(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1)
            out += block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(255)
                out += block
                block = bytearray()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def frame(msg_type, seq, payload):
    raw = bytes([msg_type, seq]) + payload
    raw += struct.pack('<H', crc16_ccitt_false(raw))
    return cobs(raw) + b'\0'


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), 'corpus', 'protocol_stream')
    assert crc16_ccitt_false(b'123456789') == 0x29B1
    ping = frame(0x02, 0, struct.pack('<I', 0xDEADBEEF))
    assert ping.hex(' ') == '02 02 07 ef be ad de 3b 71 00'
    wheel = frame(0x01, 7, struct.pack('<4fHH', 1.0, -2.5, 0.0, 4.0, 1, 100))
    assert wheel.hex(' ') == ('03 01 07 01 03 80 3f 01 03 20 c0 01 01 01 01 01 04 80 40 01 02 '
                              '64 03 e3 cd 00')
    status = frame(0x81, 3, struct.pack('<I4f3fHH', 123456, 1.0, -1.0, 0.5, 0.0, 1.5, -2.0, 9.81,
                                        0b0011, 7))
    pong = frame(0x82, 9, struct.pack('<II', 0xDEADBEEF, 654321))
    estop = frame(0x01, 8, struct.pack('<4fHH', 0, 0, 0, 0, 2, 0))
    nan = frame(0x01, 9, struct.pack('<4fHH', float('nan'), 0, 0, 0, 3, 0))
    bad_crc = bytearray(wheel)
    bad_crc[5] ^= 0x40
    nonce = b'\1\2\3\4'
    seeds = {
        'spec_ping': b'\x00' + ping,
        'spec_wheel_cmd': b'\x05' + wheel,
        'status': b'\x03' + status,
        'pong': b'\x01' + pong,
        'wheel_cmd_estop': b'\x07' + estop,
        'wheel_cmd_nan': b'\x02' + nan,
        'bad_crc_then_good': b'\x04' + bytes(bad_crc) + ping,
        'seq_gap': b'\x09' + frame(2, 10, nonce) + frame(2, 13, nonce) + frame(2, 2, nonce),
        'noise_between': b'\x0b' + b'\x00\x00\x55\xaa\x13\x00' + status + b'\x01\x01\x00' + pong,
        'oversize': b'\x06' + bytes(range(1, 100)) + b'\x00' + ping,
        'wrong_length': b'\x08' + frame(2, 1, b'\1\2\3') + frame(0x81, 1, b'\1' * 8),
        'unknown_type': b'\x0a' + frame(0x33, 1, nonce),
        'too_short': b'\x0c' + cobs(b'\x02\x00\x01') + b'\x00',
        'partial': b'\x0d' + wheel[:10],
    }
    os.makedirs(out_dir, exist_ok=True)
    for name, data in seeds.items():
        with open(os.path.join(out_dir, name), 'wb') as f:
            f.write(data)


if __name__ == '__main__':
    main()
