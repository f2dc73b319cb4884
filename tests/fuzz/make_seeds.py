#!/usr/bin/env python3
"""Writes the binary and line seeds of tests/fuzz/corpus/ (the YAML seeds are copies of config/).

Run from anywhere: tests/fuzz/make_seeds.py. The frame encoding is the one of frame_reader.hpp:
[flags: bit0 extended, bit1 rtr, bit2 fd, bit3 brs, bits 4-7 extra][id: u16 or u32][len][data].
"""
import math
import os
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")


def frame(can_id, data=b"", flags=0, extra=0):
    head = bytes([flags | (extra << 4)])
    head += struct.pack("<I" if flags & 1 else "<H", can_id)
    return head + bytes([len(data)]) + bytes(data)


def write(target, name, content):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    mode = "wb" if isinstance(content, bytes) else "w"
    with open(os.path.join(d, name), mode) as f:
        f.write(content)


def sdo(cs, index, sub, value=0):
    return bytes([cs]) + struct.pack("<HBI", index, sub, value)


def emcy(code, reg=0, vendor=b"\0\0\0\0\0"):
    return struct.pack("<HB", code, reg) + vendor


def pdo_tail(offset=0, bits=32, value=0x12345678, entry=0x607A0020, fd_bytes=64 + 13):
    return struct.pack("<HBIIB", offset, bits - 1, value, entry, fd_bytes)


def can_decoders():
    seeds = {
        "sdo_upload_request": frame(0x601, sdo(0x40, 0x6041, 0)),
        "sdo_upload_reply_u16": frame(0x581, sdo(0x4B, 0x6041, 0, 0x0237)),
        "sdo_upload_reply_u32": frame(0x583, sdo(0x43, 0x1000, 0, 0x00020192)),
        "sdo_download_u8": frame(0x602, sdo(0x2F, 0x6060, 0, 8)),
        "sdo_download_reply": frame(0x582, sdo(0x60, 0x1017, 0)),
        "sdo_abort_no_object": frame(0x581, sdo(0x80, 0x2000, 0, 0x06020000)),
        "sdo_segmented": frame(0x581, sdo(0x41, 0x1008, 0, 12)),
        "emcy_heartbeat": frame(0x085, emcy(0x8130, 0x11)),
        "emcy_overcurrent": frame(0x081, emcy(0x2310, 0x03, b"\x01\x02\x03\x04\x05")),
        "emcy_reset_short": frame(0x086, emcy(0x0000)[:3]),
        "sync": frame(0x080),
        "heartbeat_operational": frame(0x701, b"\x05"),
        "heartbeat_bootup": frame(0x704, b"\x00"),
        "heartbeat_preop": frame(0x706, b"\x7f"),
        "tpdo1_position": frame(0x181, struct.pack("<i", -123456)),
        "tpdo2_status": frame(0x281, struct.pack("<H", 0x0637)),
        # SocketCAN error frames: class in the id (CAN_ERR_CRTL 0x4, CAN_ERR_BUSOFF 0x40,
        # CAN_ERR_CNT 0x200, CAN_ERR_RESTARTED 0x100), details in the data.
        "errframe_passive": frame(0x004, bytes([0, 0x30, 0, 0, 0, 0, 0x80, 0x10]), extra=0),
        "errframe_busoff": frame(0x040, bytes(8), extra=2),
        "errframe_counters": frame(0x200, bytes([0, 0, 0, 0, 0, 0, 100, 5]), extra=1),
        "errframe_restarted": frame(0x100, bytes(8), extra=3),
        "fd_frame": frame(0x200, bytes(range(64)), flags=0x0C),
        "extended": frame(0x18FF0001, b"\x01\x02", flags=1),
    }
    for name, data in seeds.items():
        write("can_decoders", name, data + pdo_tail())


def drive_system():
    def inject(bus, fr):
        return bytes([0 | (bus << 7)]) + fr

    def cycles(n):
        return bytes([1 | ((n - 1) << 2)])

    def target(joint, delta):
        return bytes([2 | (joint << 2), (delta & 0xFF) & 0xFE])

    def raw_target(joint, value):
        return bytes([2 | (joint << 2), 1]) + struct.pack("<d", value)

    base = bytes([0x00, 0x00])  # event-driven status, classical CAN, no start-up frames
    write("drive_system", "run_only", base + cycles(32))
    write("drive_system", "emcy_then_run",
          base + cycles(4) + inject(0, frame(0x081, emcy(0x2310, 0x03))) + cycles(4))
    write("drive_system", "emcy_bus1_node5",
          base + cycles(2) + inject(1, frame(0x085, emcy(0x8130, 0x11, b"\x01\x00\x00\x00\x00"))) +
          cycles(2))
    write("drive_system", "heartbeat_preop",
          base + cycles(8) + inject(1, frame(0x704, b"\x7f")) + cycles(8))
    write("drive_system", "tpdo_short",
          base + cycles(2) + inject(0, frame(0x182, b"\x01\x02")) + cycles(2))
    write("drive_system", "status_fault",
          base + cycles(2) + inject(0, frame(0x283, struct.pack("<H", 0x0218))) + cycles(4))
    write("drive_system", "targets_move",
          base + b"".join(target(j, 40) + cycles(3) for j in range(6)) + cycles(8))
    write("drive_system", "targets_nan_inf",
          base + raw_target(0, math.nan) + cycles(2) + raw_target(1, math.inf) + cycles(2) +
          raw_target(2, 1e300) + cycles(2))
    write("drive_system", "quick_stop_then_disable", bytes([0x08, 0x00]) + cycles(4) + b"\x03" +
          cycles(8))
    write("drive_system", "cyclic_status_fd", bytes([0x03, 0x00]) + cycles(16) +
          inject(0, frame(0x181, struct.pack("<iH", 1000, 0x0637))) + cycles(2))
    startup = bytes([0x04, 0x02])
    startup += struct.pack("<H", 20) + b"\x00" + frame(0x581, sdo(0x80, 0x1017, 0, 0x06020000))
    startup += struct.pack("<H", 5) + b"\x01" + frame(0x704, b"\x00")
    write("drive_system", "startup_sdo_abort", startup + cycles(4))


def control_request():
    lines = {
        "status": '{"cmd":"status"}',
        "status_id": '{"cmd":"status","id":42}',
        "engage": '{"cmd":"engage","id":"a"}',
        "disengage": '{"cmd":"disengage"}',
        "fault_reset": '{"cmd":"fault-reset","id":null}',
        "set_scale": '{"cmd":"set-scale","k":2.5,"id":7}',
        "set_scale_min": '{"cmd":"set-scale","k":0.01}',
        "record_start": '{"cmd":"record-start","file":"run.csv"}',
        "record_stop": '{"cmd":"record-stop","id":[1,2]}',
        "unknown": '{"cmd":"explode"}',
        "not_object": '["status"]',
        "two_lines": '{"cmd":"status"}\n{"cmd":"set-scale","k":"2"}',
        "malformed": '{"cmd":"status"',
    }
    for name, line in lines.items():
        write("control_request", name, line + "\n")


def replay_csv():
    native = "t_s,x_m,y_m,z_m,qw,qx,qy,qz,buttons\n"
    rows = []
    for i in range(6):
        t = i * 0.001
        rows.append(f"{t:.3f},{0.01 * math.sin(t * 50):.6f},0.002,{-0.001 * i:.6f},1,0,0,0,{i % 2}")
    write("replay_csv", "native.csv", native + "\n".join(rows) + "\n")
    write("replay_csv", "no_header.csv", "0,0,0,0,1,0,0,0,0\n0.001,0.0001,0,0,1,0,0,0,1\n")
    write("replay_csv", "positions_only.csv",
          "# a comment\nt_s,x_m,y_m,z_m\n0.000,0.001,0,0\n0.010,0.002,0,0\n\n0.020,0.003,0,0\n")
    write("replay_csv", "nanoseconds.csv",
          "t_ns,x_m,y_m,z_m\n1000000,0,0,0\n2000000,0.001,0,0\n3000000,0.002,0,0\n")
    write("replay_csv", "recorder.csv",
          "t_s,cycle,state,clutch,master_buttons,k_x,k_y,k_z,master_raw_x_m,master_raw_y_m,"
          "master_raw_z_m,master_x_m,master_y_m,master_z_m\n"
          "0.000000,0,following,1,1,1,2,3,0.001,0.002,0.003,0.001,0.002,0.003\n"
          "0.001000,1,following,1,1,1,2,3,0.0011,0.002,0.003,0.0011,0.002,0.003\n")
    write("replay_csv", "rotated.csv",
          native + "0,0,0,0,0.7071068,0.7071068,0,0,0\n0.5,0,0,0,0.7071068,0,0.7071068,0,2\n")


def config():
    for src in ("teleopd.yaml", "examples/hardware.yaml", "examples/hil.yaml"):
        name = os.path.basename(src)
        d = os.path.join(CORPUS, "config")
        os.makedirs(d, exist_ok=True)
        shutil.copyfile(os.path.join(ROOT, "config", src), os.path.join(d, name))


if __name__ == "__main__":
    can_decoders()
    drive_system()
    control_request()
    replay_csv()
    config()
