#!/usr/bin/env python3
"""gen.py — generates both sides of the synhand protocol from protocol/synhand.toml.

Writes:
  firmware/core/generated/protocol.h     C++14 (C headers only) for the board and the simulator
  host/synhand/protocol/generated.py     the Python side
  protocol/vectors.json                  golden frames (hex) with their decoded meaning
  firmware/test/generated_vectors.h      the same vectors for the C++ tests

`python protocol/gen.py` regenerates; `python protocol/gen.py --check` exits 1 when any
generated file differs from what the definition produces (CI runs it). Only the standard
library is used, so the generator runs before any virtual environment exists.
"""
from __future__ import annotations

import argparse
import json
import math
import struct
import sys
import tomllib
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFINITION = ROOT / "protocol" / "synhand.toml"
OUT_CPP = ROOT / "firmware" / "core" / "generated" / "protocol.h"
OUT_PY = ROOT / "host" / "synhand" / "protocol" / "generated.py"
OUT_VECTORS = ROOT / "protocol" / "vectors.json"
OUT_CPP_VECTORS = ROOT / "firmware" / "test" / "generated_vectors.h"

TYPES = {
    # name: (struct code, size, C type, signed, is_float)
    "u8": ("B", 1, "uint8_t"),
    "i8": ("b", 1, "int8_t"),
    "u16": ("H", 2, "uint16_t"),
    "i16": ("h", 2, "int16_t"),
    "u32": ("I", 4, "uint32_t"),
    "i32": ("i", 4, "int32_t"),
    "f32": ("f", 4, "float"),
}


# ------------------------------------------------------------------ the definition
def load(path: Path = DEFINITION) -> dict:
    with open(path, "rb") as f:
        spec = tomllib.load(f)
    validate(spec)
    check_framing(spec)
    return spec


def canonical(value) -> bytes:
    """The definition's canonical byte form (docs/protocol.md, "The schema hash"): what the
    schema hash is the CRC-32 of, reproducible from any TOML parser in any language."""
    if isinstance(value, bool):
        return b"true" if value else b"false"
    if isinstance(value, int):
        return str(value).encode()
    if isinstance(value, float):
        return b"f" + struct.pack(">d", value).hex().encode()
    if isinstance(value, str):
        return b'"' + value.replace("\\", "\\\\").replace('"', '\\"').encode("utf-8") + b'"'
    if isinstance(value, list):
        return b"[" + b",".join(canonical(v) for v in value) + b"]"
    if isinstance(value, dict):
        items = sorted(value.items(), key=lambda kv: kv[0].encode("utf-8"))
        return b"{" + b",".join(canonical(k) + b":" + canonical(v) for k, v in items) + b"}"
    raise SystemExit(f"gen.py: the definition holds a {type(value).__name__}, which has no canonical form")


def schema_hash(spec: dict) -> int:
    return zlib.crc32(canonical(spec)) & 0xFFFFFFFF


def parse_type(t: str) -> tuple[str, int]:
    if "[" in t:
        base, n = t[:-1].split("[")
        return base, int(n)
    return t, 1


def fields_of(msg: dict) -> list[tuple[str, str, int, str]]:
    out = []
    for name, t, doc in msg["fields"]:
        base, n = parse_type(t)
        out.append((name, base, n, doc))
    return out


def payload_len(msg: dict) -> int:
    return sum(TYPES[b][1] * n for _, b, n, _ in fields_of(msg))


def check_canonical(value, where: str = "") -> None:
    """What the canonical form leaves out: datetimes, NaN and infinities, control characters."""
    if isinstance(value, dict):
        for k, v in value.items():
            check_canonical(k, where)
            check_canonical(v, f"{where}.{k}" if where else k)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_canonical(v, f"{where}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise SystemExit(f"gen.py: {where}: {value} (the definition holds finite numbers only)")
    elif isinstance(value, str) and any(ord(c) < 0x20 or ord(c) == 0x7F for c in value):
        raise SystemExit(f"gen.py: {where}: a control character in {value!r}")
    elif not isinstance(value, (bool, int, float, str, dict, list)):
        raise SystemExit(f"gen.py: {where}: a {type(value).__name__} (no dates or times in the definition)")


def validate(spec: dict) -> None:
    check_canonical(spec)
    ids = {}
    maxp = spec["protocol"]["max_payload"]
    for name, m in spec["messages"].items():
        if m["id"] in ids:
            raise SystemExit(f"gen.py: message id 0x{m['id']:02X} used by {ids[m['id']]} and {name}")
        ids[m["id"]] = name
        for fname, t, _ in m["fields"]:
            base, _n = parse_type(t)
            if base not in TYPES:
                raise SystemExit(f"gen.py: {name}.{fname}: unknown type {t}")
        if payload_len(m) > maxp:
            raise SystemExit(f"gen.py: {name} payload {payload_len(m)} > max_payload {maxp}")
        if m["dir"] == "cmd" and m.get("reply") not in spec["messages"]:
            raise SystemExit(f"gen.py: command {name} names no known reply")
        if m["dir"] in ("cmd", "notify") and m["id"] >= 0x80:
            raise SystemExit(f"gen.py: host->board message {name} must have an id below 0x80")
        if m["dir"] in ("reply", "stream") and m["id"] < 0x80:
            raise SystemExit(f"gen.py: board->host message {name} must have an id of 0x80 or more")
    if len(spec["config"]) > 255:
        raise SystemExit("gen.py: too many config parameters")
    index_counts = {"dc_channel": "max_dc_joints", "servo_channel": "max_servos", "accel_axis": "accel_axes"}
    for p in spec["config"]:
        if not (p["min"] <= p["default"] <= p["max"]):
            raise SystemExit(f"gen.py: config {p['name']}: default outside [min, max]")
        index = p.get("index")
        if (p["count"] > 1) != (index is not None):
            raise SystemExit(f"gen.py: config {p['name']}: an array needs an index kind, a scalar has none")
        if index is not None:
            if index not in index_counts:
                raise SystemExit(f"gen.py: config {p['name']}: index {index!r} is not one of {', '.join(index_counts)}")
            if p["count"] != spec["constants"][index_counts[index]]:
                raise SystemExit(f"gen.py: config {p['name']}: count {p['count']} is not {index_counts[index]}")


def is_enum_param(p: dict) -> bool:
    """A config parameter holding an enum value (its unit names the enum): whole numbers only."""
    return p["unit"].startswith("enum ")


def camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def max_raw_frame(spec: dict) -> int:
    """header | payload of the largest frame, before COBS."""
    return spec["protocol"]["header_len"] + spec["protocol"]["max_payload"]


def max_frame_wire(spec: dict) -> int:
    raw = max_raw_frame(spec)
    # COBS overhead, the check bytes and the 0x00 delimiter
    return raw + (raw + 253) // 254 + spec["protocol"]["check_len"] + 1


def check_framing(spec: dict) -> None:
    """The check's parameters are the ones the codecs implement: refuse anything else."""
    P = spec["protocol"]
    if P["check"] != "CRC-32/ISO-HDLC" or P["check_bits"] != 32 or P["check_value"] != 0xCBF43926:
        raise SystemExit("gen.py: the frame check is CRC-32/ISO-HDLC (32 bits, check value 0xCBF43926)")
    if P["check_len"] * 7 < P["check_bits"]:
        raise SystemExit("gen.py: check_len bytes of 7 bits do not hold check_bits")
    if ref_crc32(b"123456789") != P["check_value"]:
        raise SystemExit("gen.py: the reference CRC-32 misses its check value")


# ------------------------------------------------------------------ reference codec
# A plain implementation used only to produce the golden vectors; the host's codec uses
# the `cobs` package and binascii, the board its own C++: the tests hold them all equal.
def ref_crc32(data: bytes) -> int:
    """CRC-32/ISO-HDLC a bit at a time: poly 0x04C11DB7 reflected (0xEDB88320), init and xorout 0xFFFFFFFF."""
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xEDB88320 if crc & 1 else crc >> 1
    return crc ^ 0xFFFFFFFF


def ref_check(crc: int, n: int = 5) -> bytes:
    """The CRC on the wire: n bytes of 7 bits, least significant group first, bit 7 set."""
    return bytes(0x80 | ((crc >> (7 * i)) & 0x7F) for i in range(n))


def ref_wire(encoded: bytes) -> bytes:
    """COBS-encoded bytes as a frame on the wire: the check over them, then the delimiter."""
    return encoded + ref_check(ref_crc32(encoded)) + b"\x00"


def ref_cobs(data: bytes) -> bytes:
    out = bytearray([0])
    code_at, code = 0, 1
    for b in data:
        if b == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
        else:
            out.append(b)
            code += 1
            if code == 0xFF:
                out[code_at] = code
                code_at, code = len(out), 1
                out.append(0)
    out[code_at] = code
    return bytes(out)


def ref_pack(msg: dict, values: dict) -> bytes:
    out = b""
    for name, base, n, _ in fields_of(msg):
        v = values.get(name, [0] * n if n > 1 else 0)
        vs = v if n > 1 else [v]
        if len(vs) != n:
            raise SystemExit(f"gen.py: vector field {name} needs {n} values")
        out += struct.pack("<" + TYPES[base][0] * n, *vs)
    return out


def ref_frame(spec: dict, msg: dict, seq: int, values: dict) -> bytes:
    raw = struct.pack("<BBH", spec["protocol"]["version"], msg["id"], seq) + ref_pack(msg, values)
    return ref_wire(ref_cobs(raw))


# Golden vectors: (name, message, seq, fields). Chosen to hit zeros in the payload (COBS),
# negative numbers, floats, full arrays and the largest frame.
VECTORS = [
    ("hello", "hello", 1, {}),
    ("heartbeat", "heartbeat", 0, {"host_time_us": 123456789}),
    ("set_mode_torque_all", "set_mode", 7, {"mask": 0x0F, "mode": 2}),
    ("set_position_mixed", "set_position", 0x1234, {"mask": 0x13, "target": [15708, -7854, 0, 0, 3000, 0, 0, -1]}),
    ("set_torque", "set_torque", 65535, {"mask": 0x05, "torque": [200, 0, -285, 127]}),
    ("set_config_kp", "set_config", 42, {"param": 0, "index": 2, "value": 2500.5}),
    ("clear_faults", "clear_faults", 9, {"mask": 0xFFFFFFFF}),
    ("ack", "ack", 7, {"msg": 0x10, "state": 0}),
    ("nack_range", "nack", 8, {"msg": 0x11, "error": 4, "detail": 1}),
    ("hello_reply", "hello_reply", 1, {"role": 2, "fw_major": 0, "fw_minor": 1, "fw_patch": 0,
                                        "build_id": 0xDEADBEEF, "reset_cause": 2, "schema_hash": 0x01020304,
                                        "n_dc": 3, "n_servo": 1, "has_accel": 1, "board_time_us": 1000000}),
    ("telemetry", "telemetry", 300, {"board_time_us": 5000000, "state": 0, "faults": 0, "modes": 0b10101001,
                                     "position": [100, -200, 300, -400],
                                     "current": [150, -20, 0, 1600],
                                     "pwm": [1000, -1000, 0, 5], "thermal": [0, 10, 100, 255]}),
    ("accel_bulk_full", "accel_bulk", 2, {"t0_us": 4000000, "dt_us": 2000, "overflow": 3, "count": 8,
                                          "samples": [((i * 37) % 2001) - 1000 for i in range(48)]}),
    ("servo_targets", "servo_targets", 3, {"target": [0, 15708, -1, 0]}),
    ("event_config_defaults", "event", 0, {"code": 2, "arg": 1, "board_time_us": 12}),
]


def make_vectors(spec: dict) -> list[dict]:
    out = []
    for name, mname, seq, values in VECTORS:
        msg = spec["messages"][mname]
        unknown = set(values) - {f[0] for f in msg["fields"]}
        if unknown:
            sys.exit(f"gen.py: vector {name}: {mname} has no field(s) {', '.join(sorted(unknown))}")
        wire = ref_frame(spec, msg, seq, values)
        payload = ref_pack(msg, values)
        out.append({"name": name, "message": mname, "id": msg["id"], "seq": seq, "fields": values,
                    "payload_hex": payload.hex(), "frame_hex": wire.hex(), "valid": True})
    # Frames a decoder must refuse, each with the reason.
    good = bytes.fromhex(out[2]["frame_hex"])
    raw = struct.pack("<BBH", spec["protocol"]["version"], 0x10, 7) + bytes([0x0F, 2])
    enc = ref_cobs(raw)
    bad_crc = enc + ref_check(ref_crc32(enc) ^ 0x00000001) + b"\x00"
    # The right CRC, but a check byte without its marker bit, or with the spare bits of the last set.
    marker = bytearray(ref_wire(enc))
    marker[-3] &= 0x7F
    spare = bytearray(ref_wire(enc))
    spare[-2] |= 0x10
    raw_v = struct.pack("<BBH", 99, 0x01, 1)
    bad_version = ref_wire(ref_cobs(raw_v))
    too_short = ref_wire(ref_cobs(b"\x01\x01"))
    no_check = b"\x81\x82\x83\x00"  # fewer bytes than the check alone
    oversize_raw = bytes([1, 0x11, 0, 0]) + bytes(range(1, 200))
    oversize = ref_wire(ref_cobs(oversize_raw))
    bad_cobs = ref_wire(bytes([0x05, 0x01, 0x02]))  # code says 4 data bytes follow; only 2 do
    out += [
        {"name": "bad_crc", "frame_hex": bad_crc.hex(), "valid": False, "error": "crc"},
        {"name": "bad_marker", "frame_hex": bytes(marker).hex(), "valid": False, "error": "crc"},
        {"name": "bad_spare_bits", "frame_hex": bytes(spare).hex(), "valid": False, "error": "crc"},
        {"name": "no_check", "frame_hex": no_check.hex(), "valid": False, "error": "short"},
        {"name": "bad_version", "frame_hex": bad_version.hex(), "valid": False, "error": "version"},
        {"name": "too_short", "frame_hex": too_short.hex(), "valid": False, "error": "short"},
        {"name": "oversize", "frame_hex": oversize.hex(), "valid": False, "error": "too_long"},
        {"name": "bad_cobs", "frame_hex": bad_cobs.hex(), "valid": False, "error": "cobs"},
        # A valid frame behind line noise: the decoder resyncs at the delimiter.
        {"name": "garbage_then_frame", "frame_hex": (b"\x13\x37\xff\x00" + good).hex(), "valid": True,
         "after_garbage": True, "message": "set_mode", "id": 0x10, "seq": 7,
         "payload_hex": out[2]["payload_hex"], "fields": out[2]["fields"]},
    ]
    return out


# ------------------------------------------------------------------ C++ emitter
def cpp_literal(v: float) -> str:
    r = repr(float(v))
    if "e" not in r and "." not in r:
        r += ".0"
    return r + "f"


def emit_cpp(spec: dict) -> str:
    P = spec["protocol"]
    C = spec["constants"]
    h = schema_hash(spec)
    L = []
    w = L.append
    w("// protocol.h — GENERATED by protocol/gen.py from protocol/synhand.toml. Do not edit.")
    w("// The wire format, enums, fault bits, messages and config parameters of the synhand")
    w("// serial protocol, for the board firmware and the native simulator (C++14, C headers).")
    w("#pragma once")
    w("#include <stdint.h>")
    w("#include <string.h>")
    w("")
    w("namespace synhand {")
    w("namespace proto {")
    w("")
    w(f"static const uint32_t kSchemaHash = 0x{h:08X}u;")
    w(f"static const uint8_t kProtocolVersion = {P['version']};")
    w(f"static const uint32_t kBaud = {P['baud']}ul;")
    w(f"static const uint8_t kMaxPayload = {P['max_payload']};")
    w(f"static const uint8_t kHeaderLen = {P['header_len']};")
    w(f"static const uint8_t kCheckLen = {P['check_len']};  // the CRC on the wire: 7 bits a byte, bit 7 set")
    w(f"static const uint8_t kCheckBits = {P['check_bits']};")
    w(f"static const uint8_t kMaxRawFrame = {max_raw_frame(spec)};  // header | payload, before COBS")
    w(f"static const uint8_t kMaxWireFrame = {max_frame_wire(spec)};  // COBS-encoded, with the delimiter")
    w(f"static const uint32_t kCheckValue = 0x{P['check_value']:08X}ul;  // {P['check']} of \"123456789\"")
    fw = P["firmware_version"]
    w(f"static const uint8_t kFirmwareMajor = {fw[0]}, kFirmwareMinor = {fw[1]}, kFirmwarePatch = {fw[2]};")
    w(f"static const uint8_t kConfigLayoutVersion = {spec['config_layout']['version']};")
    for k, v in C.items():
        if isinstance(v, float):
            w(f"static constexpr float k{camel(k)} = {cpp_literal(v)};")
        else:
            w(f"static const uint16_t k{camel(k)} = {v};")
    w("")
    for ename, e in spec["enums"].items():
        w(f"// {e['doc']}")
        w(f"enum {ename} : uint8_t {{")
        for vname, val in e["values"].items():
            w(f"  {ename.upper()}_{vname.upper()} = {val},")
        w("};")
        w("")
    w("// Fault bits; per-joint faults are the base bit + 4*joint.")
    for fname, bit in spec["faults"].items():
        if fname.endswith("_j"):
            w(f"static const uint8_t kFaultBit{camel(fname[:-2])}J0 = {bit};")
            w(f"inline uint32_t fault_{fname[:-2]}(uint8_t j) {{ return 1ul << ({bit} + 4 * j); }}")
        else:
            w(f"static const uint32_t FAULT_{fname.upper()} = 1ul << {bit};")
    w("")
    w("enum MsgId : uint8_t {")
    for mname, m in spec["messages"].items():
        w(f"  MSG_{mname.upper()} = 0x{m['id']:02X},")
    w("};")
    w("")
    w("// Little-endian field access, independent of the host's byte order and alignment. Forced")
    w("// inline: called once per field, these calls dominated packing a telemetry frame on the AVR.")
    w("#if defined(__GNUC__)")
    w("#define SYNHAND_PROTO_INLINE inline __attribute__((always_inline))")
    w("#else")
    w("#define SYNHAND_PROTO_INLINE inline")
    w("#endif")
    w("SYNHAND_PROTO_INLINE void put_u8(uint8_t*& p, uint8_t v) { *p++ = v; }")
    w("SYNHAND_PROTO_INLINE void put_u16(uint8_t*& p, uint16_t v) { *p++ = (uint8_t)v; *p++ = (uint8_t)(v >> 8); }")
    w("SYNHAND_PROTO_INLINE void put_u32(uint8_t*& p, uint32_t v) { put_u16(p, (uint16_t)v); put_u16(p, (uint16_t)(v >> 16)); }")
    w("SYNHAND_PROTO_INLINE void put_i8(uint8_t*& p, int8_t v) { put_u8(p, (uint8_t)v); }")
    w("SYNHAND_PROTO_INLINE void put_i16(uint8_t*& p, int16_t v) { put_u16(p, (uint16_t)v); }")
    w("SYNHAND_PROTO_INLINE void put_i32(uint8_t*& p, int32_t v) { put_u32(p, (uint32_t)v); }")
    w("SYNHAND_PROTO_INLINE void put_f32(uint8_t*& p, float v) { uint32_t u; memcpy(&u, &v, 4); put_u32(p, u); }")
    w("SYNHAND_PROTO_INLINE uint8_t get_u8(const uint8_t*& p) { return *p++; }")
    w("SYNHAND_PROTO_INLINE uint16_t get_u16(const uint8_t*& p) { uint16_t v = (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); p += 2; return v; }")
    w("SYNHAND_PROTO_INLINE uint32_t get_u32(const uint8_t*& p) { uint32_t lo = get_u16(p); uint32_t hi = get_u16(p); return lo | (hi << 16); }")
    w("SYNHAND_PROTO_INLINE int8_t get_i8(const uint8_t*& p) { return (int8_t)get_u8(p); }")
    w("SYNHAND_PROTO_INLINE int16_t get_i16(const uint8_t*& p) { return (int16_t)get_u16(p); }")
    w("SYNHAND_PROTO_INLINE int32_t get_i32(const uint8_t*& p) { return (int32_t)get_u32(p); }")
    w("SYNHAND_PROTO_INLINE float get_f32(const uint8_t*& p) { uint32_t u = get_u32(p); float v; memcpy(&v, &u, 4); return v; }")
    w("")
    for mname, m in spec["messages"].items():
        cname = camel(mname)
        n = payload_len(m)
        w(f"// {m['doc']}")
        w(f"struct {cname} {{")
        w(f"  static const uint8_t kId = 0x{m['id']:02X};")
        w(f"  static const uint8_t kLen = {n};")
        for fname, base, cnt, doc in fields_of(m):
            ct = TYPES[base][2]
            arr = f"[{cnt}]" if cnt > 1 else ""
            cm = f"  // {doc}" if doc else ""
            w(f"  {ct} {fname}{arr};{cm}")
        w("  void pack(uint8_t* out) const {")
        if n == 0:
            w("    (void)out;")
        else:
            w("    uint8_t* p = out;")
        for fname, base, cnt, _ in fields_of(m):
            if cnt > 1:
                w(f"    for (uint8_t i = 0; i < {cnt}; ++i) put_{base}(p, {fname}[i]);")
            else:
                w(f"    put_{base}(p, {fname});")
        w("  }")
        w("  void unpack(const uint8_t* in) {")
        if n == 0:
            w("    (void)in;")
        else:
            w("    const uint8_t* p = in;")
        for fname, base, cnt, _ in fields_of(m):
            if cnt > 1:
                w(f"    for (uint8_t i = 0; i < {cnt}; ++i) {fname}[i] = get_{base}(p);")
            else:
                w(f"    {fname} = get_{base}(p);")
        w("  }")
        w("};")
        w("")
    w("// Payload length of a message id, or 0xFF for an id this definition does not know.")
    w("inline uint8_t payload_len(uint8_t id) {")
    w("  switch (id) {")
    for mname, m in spec["messages"].items():
        w(f"    case 0x{m['id']:02X}: return {payload_len(m)};")
    w("    default: return 0xFF;")
    w("  }")
    w("}")
    w("")
    w("// Host messages that may run twice with no harm (queries, notifications); the rest are")
    w("// filtered by seq so that each runs exactly once.")
    w("inline bool is_idempotent(uint8_t id) {")
    w("  switch (id) {")
    for mname, m in spec["messages"].items():
        if (m["dir"] == "cmd" and m.get("idempotent")) or m["dir"] == "notify":
            w(f"    case 0x{m['id']:02X}:")
    w("      return true;")
    w("    default: return false;")
    w("  }")
    w("}")
    w("")
    w("// Decodes a host->board payload and calls ctx.on(msg) or ctx.on(msg, reply) for it.")
    w("// A command's handler returns an Error; ERROR_NONE makes the dispatcher send the reply")
    w("// (ACK, or the data reply the handler filled in), anything else a NACK. A message with no")
    w("// handler does not compile: adding a message means handling it.")
    w("// Returns the error to NACK with, or ERROR_NONE once a reply was sent (or none is due).")
    w("template <class Ctx>")
    w("uint8_t dispatch(Ctx& ctx, uint8_t id, uint16_t seq, const uint8_t* payload, uint8_t len) {")
    w("  switch (id) {")
    for mname, m in spec["messages"].items():
        if m["dir"] not in ("cmd", "notify"):
            continue
        cname = camel(mname)
        w(f"    case {cname}::kId: {{")
        w(f"      if (len != {cname}::kLen) return ERROR_BAD_LENGTH;")
        w(f"      {cname} m;")
        w("      m.unpack(payload);")
        if m["dir"] == "notify":
            w("      ctx.on(m);")
            w("      return ERROR_NONE;")
        elif m["reply"] == "ack":
            w("      uint8_t e = ctx.on(m);")
            w(f"      if (e == ERROR_NONE) ctx.send_ack(seq, {cname}::kId);")
            w("      return e;")
        else:
            rname = camel(m["reply"])
            w(f"      {rname} r;")
            w("      memset(&r, 0, sizeof r);")
            w("      uint8_t e = ctx.on(m, r);")
            w("      if (e == ERROR_NONE) ctx.send_reply(seq, r);")
            w("      return e;")
        w("    }")
    w("    default:")
    w("      return ERROR_UNKNOWN_MESSAGE;")
    w("  }")
    w("}")
    w("")
    # Config
    w("// ---- config parameters (stored in EEPROM in this order) ----")
    w("enum ConfigParam : uint8_t {")
    for i, p in enumerate(spec["config"]):
        w(f"  CFG_{p['name'].upper()} = {i},  // {p['unit']}: {p['doc']}")
    w(f"  CFG_COUNT = {len(spec['config'])}")
    w("};")
    w("")
    w("struct Config {")
    for p in spec["config"]:
        arr = f"[{p['count']}]" if p["count"] > 1 else ""
        w(f"  float {p['name']}{arr};  // {p['unit']}")
    w("};")
    w("")
    w("// Each parameter's default: what config_defaults() fills in, and what every module's")
    w("// *_defaults() starts from (one source: this definition).")
    for p in spec["config"]:
        w(f"static constexpr float kDefault{camel(p['name'])} = {cpp_literal(p['default'])};  // {p['unit']}")
    w("")
    w("inline void config_defaults(Config& c) {")
    for p in spec["config"]:
        if p["count"] > 1:
            w(f"  for (uint8_t i = 0; i < {p['count']}; ++i) c.{p['name']}[i] = kDefault{camel(p['name'])};")
        else:
            w(f"  c.{p['name']} = kDefault{camel(p['name'])};")
    w("}")
    w("")
    w("// Finds a parameter element; false for an unknown parameter or index.")
    w("inline bool config_ref(Config& c, uint8_t param, uint8_t index, float** value, float* lo, float* hi) {")
    w("  switch (param) {")
    for i, p in enumerate(spec["config"]):
        ref = f"&c.{p['name']}[index]" if p["count"] > 1 else f"&c.{p['name']}"
        w(f"    case {i}: if (index >= {p['count']}) return false; *value = {ref}; "
          f"*lo = {cpp_literal(p['min'])}; *hi = {cpp_literal(p['max'])}; return true;")
    w("    default: return false;")
    w("  }")
    w("}")
    w("")
    w("// What the elements of a parameter are (its `index` kind): none for a scalar or an unknown id.")
    w("enum ConfigIndex : uint8_t { CONFIG_INDEX_NONE = 0, CONFIG_INDEX_DC_CHANNEL, CONFIG_INDEX_SERVO_CHANNEL, "
      "CONFIG_INDEX_ACCEL_AXIS };")
    w("inline ConfigIndex config_index(uint8_t param) {")
    w("  switch (param) {")
    kinds = {"dc_channel": "CONFIG_INDEX_DC_CHANNEL", "servo_channel": "CONFIG_INDEX_SERVO_CHANNEL",
             "accel_axis": "CONFIG_INDEX_ACCEL_AXIS"}
    for i, p in enumerate(spec["config"]):
        if p.get("index"):
            w(f"    case {i}: return {kinds[p['index']]};")
    w("    default: return CONFIG_INDEX_NONE;")
    w("  }")
    w("}")
    w("")
    w("// The default of a parameter (every element of a per-joint parameter has the same).")
    w("inline float config_default(uint8_t param) {")
    w("  switch (param) {")
    for i, p in enumerate(spec["config"]):
        w(f"    case {i}: return kDefault{camel(p['name'])};")
    w("    default: return 0.0f;")
    w("  }")
    w("}")
    w("")
    w("// The one check of a value: inside [min, max] (NaN fails every comparison, so it never")
    w("// passes), and a whole number for a parameter whose unit is an enum. set_config, a stored")
    w("// config as it is loaded and a migrated one all go through it.")
    w("inline bool config_value_ok(uint8_t param, float value, float lo, float hi) {")
    w("  if (!(value >= lo && value <= hi)) return false;")
    w("  switch (param) {")
    for i, p in enumerate(spec["config"]):
        if is_enum_param(p):
            w(f"    case {i}:")
    w("      return static_cast<float>(static_cast<int32_t>(value)) == value;")
    w("    default: return true;")
    w("  }")
    w("}")
    w("")
    w("// Sets a parameter element after checking it; returns the Error to NACK with.")
    w("inline uint8_t config_set(Config& c, uint8_t param, uint8_t index, float value) {")
    w("  float* v; float lo, hi;")
    w("  if (!config_ref(c, param, index, &v, &lo, &hi)) return ERROR_BAD_PARAM;")
    w("  if (!config_value_ok(param, value, lo, hi)) return ERROR_OUT_OF_RANGE;")
    w("  *v = value;")
    w("  return ERROR_NONE;")
    w("}")
    w("")
    w("// Puts every element that fails config_value_ok back to its default; returns how many did")
    w("// and, in *first, the first of them as param | index << 8. For a config loaded from EEPROM")
    w("// or migrated from an older layout: its CRC says it was stored intact, not that it is sane.")
    w("inline uint16_t config_sanitize(Config& c, uint16_t* first) {")
    w("  uint16_t bad = 0;")
    w("  for (uint8_t p = 0; p < CFG_COUNT; ++p) {")
    w("    float* v; float lo, hi;")
    w("    for (uint8_t i = 0; config_ref(c, p, i, &v, &lo, &hi); ++i) {")
    w("      if (config_value_ok(p, *v, lo, hi)) continue;")
    w("      if (!bad++) *first = static_cast<uint16_t>(p | (i << 8));")
    w("      *v = config_default(p);")
    w("    }")
    w("  }")
    w("  return bad;")
    w("}")
    w("")
    w("}  // namespace proto")
    w("}  // namespace synhand")
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------ Python emitter
def emit_py(spec: dict) -> str:
    P = spec["protocol"]
    h = schema_hash(spec)
    L = []
    w = L.append
    w('"""generated.py — GENERATED by protocol/gen.py from protocol/synhand.toml. Do not edit.')
    w("")
    w("Constants, enums, fault bits, message layouts and config parameters of the synhand")
    w('serial protocol. synhand.protocol.codec builds frames from these."""')
    w("from __future__ import annotations")
    w("")
    w("from dataclasses import dataclass, field")
    w("from enum import IntEnum")
    w("")
    w(f"SCHEMA_HASH = 0x{h:08X}")
    w(f"PROTOCOL_VERSION = {P['version']}")
    w(f"BAUD = {P['baud']}")
    w(f"MAX_PAYLOAD = {P['max_payload']}")
    w(f"HEADER_LEN = {P['header_len']}")
    w(f"CHECK_LEN = {P['check_len']}")
    w(f"CHECK_BITS = {P['check_bits']}")
    w(f"MAX_RAW_FRAME = {max_raw_frame(spec)}")
    w(f"MAX_WIRE_FRAME = {max_frame_wire(spec)}")
    w(f"CHECK_NAME = {P['check']!r}")
    w(f"CHECK_VALUE = 0x{P['check_value']:08X}")
    w(f"FIRMWARE_VERSION = {tuple(P['firmware_version'])!r}")
    w(f"CONFIG_LAYOUT_VERSION = {spec['config_layout']['version']}")
    w("")
    w("CONSTANTS = {")
    for k, v in spec["constants"].items():
        w(f"    {k!r}: {v!r},")
    w("}")
    w("")
    for ename, e in spec["enums"].items():
        w("")
        w(f"class {ename}(IntEnum):")
        w(f'    """{e["doc"]}"""')
        for vname, val in e["values"].items():
            w(f"    {vname.upper()} = {val}")
        w("")
    w("")
    w("# Fault bits; names ending in _j are per joint: bit = base + 4 * joint.")
    w("FAULT_BITS = {")
    for fname, bit in spec["faults"].items():
        w(f"    {fname!r}: {bit},")
    w("}")
    w("")
    w("")
    w("@dataclass(frozen=True)")
    w("class FieldSpec:")
    w("    name: str")
    w("    type: str")
    w("    count: int")
    w("    doc: str")
    w("")
    w("")
    w("@dataclass(frozen=True)")
    w("class MessageSpec:")
    w("    name: str")
    w("    id: int")
    w("    dir: str")
    w("    reply: str | None")
    w("    idempotent: bool")
    w("    fields: tuple[FieldSpec, ...]")
    w("    format: str")
    w("    length: int")
    w("    doc: str")
    w("")
    w("")
    w("MESSAGES = {")
    for mname, m in spec["messages"].items():
        fmt = "<" + "".join(TYPES[b][0] * n for _, b, n, _ in fields_of(m))
        fs = ", ".join(f"FieldSpec({f!r}, {b!r}, {n}, {d!r})" for f, b, n, d in fields_of(m))
        if fs:
            fs += ","
        w(f"    {mname!r}: MessageSpec({mname!r}, 0x{m['id']:02X}, {m['dir']!r}, {m.get('reply')!r}, "
          f"{bool(m.get('idempotent', False))}, ({fs}), {fmt!r}, {payload_len(m)}, {m['doc']!r}),")
    w("}")
    w("MESSAGES_BY_ID = {m.id: m for m in MESSAGES.values()}")
    w("")
    w("")
    w("@dataclass(frozen=True)")
    w("class ConfigParam:")
    w("    id: int")
    w("    name: str")
    w("    count: int")
    w("    unit: str")
    w("    default: float")
    w("    min: float")
    w("    max: float")
    w("    doc: str")
    w("    index: str = ''  # what an array's elements are: dc_channel, servo_channel, accel_axis")
    w("")
    w("")
    w("CONFIG = {")
    for i, p in enumerate(spec["config"]):
        w(f"    {p['name']!r}: ConfigParam({i}, {p['name']!r}, {p['count']}, {p['unit']!r}, {float(p['default'])!r}, "
          f"{float(p['min'])!r}, {float(p['max'])!r}, {p['doc']!r}" + (f", {p['index']!r}" if p.get("index") else "")
          + "),")
    w("}")
    w("CONFIG_BY_ID = {p.id: p for p in CONFIG.values()}")
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------ vectors for C++
def emit_cpp_vectors(spec: dict, vectors: list[dict]) -> str:
    L = []
    w = L.append
    w("// generated_vectors.h — GENERATED by protocol/gen.py from protocol/vectors.json. Do not edit.")
    w("// The golden frames for the C++ tests, with a check of every decoded field.")
    w("#pragma once")
    w("#include <stdint.h>")
    w('#include "core/generated/protocol.h"')
    w("")
    w("namespace golden {")
    w("")
    w("struct Vector {")
    w("  const char* name;")
    w("  bool valid;")
    w("  bool after_garbage;")
    w("  uint8_t id;")
    w("  uint16_t seq;")
    w("  const uint8_t* payload;")
    w("  uint8_t payload_len;")
    w("  const uint8_t* frame;")
    w("  uint16_t frame_len;")
    w("  const char* error;")
    w("};")
    w("")

    def arr(name, hexs):
        b = bytes.fromhex(hexs)
        body = ", ".join(f"0x{x:02X}" for x in b) or "0"
        w(f"static const uint8_t {name}[] = {{{body}}};")

    for i, v in enumerate(vectors):
        arr(f"kFrame{i}", v["frame_hex"])
        arr(f"kPayload{i}", v.get("payload_hex", ""))
    w("")
    w("static const Vector kVectors[] = {")
    for i, v in enumerate(vectors):
        plen = len(bytes.fromhex(v.get("payload_hex", "")))
        flen = len(bytes.fromhex(v["frame_hex"]))
        w(f"  {{\"{v['name']}\", {str(v['valid']).lower()}, {str(v.get('after_garbage', False)).lower()}, "
          f"0x{v.get('id', 0):02X}, {v.get('seq', 0)}, kPayload{i}, {plen}, kFrame{i}, {flen}, "
          f"\"{v.get('error', '')}\"}},")
    w("};")
    w(f"static const unsigned kVectorCount = {len(vectors)};")
    w("")
    w("// Unpacks vector i's payload into its message type and compares every field with the")
    w("// decoded meaning in vectors.json. Returns the number of mismatching fields.")
    w("inline int check_fields(unsigned i) {")
    w("  using namespace synhand::proto;")
    w("  int bad = 0;")
    w("  switch (i) {")
    for i, v in enumerate(vectors):
        if not v["valid"]:
            continue
        m = spec["messages"][v["message"]]
        cname = camel(v["message"])
        w(f"    case {i}: {{")
        w(f"      {cname} m;")
        w(f"      m.unpack(kPayload{i});")
        for fname, base, cnt, _ in fields_of(m):
            val = v["fields"].get(fname, [0] * cnt if cnt > 1 else 0)
            vals = val if cnt > 1 else [val]
            for k, x in enumerate(vals):
                acc = f"m.{fname}[{k}]" if cnt > 1 else f"m.{fname}"
                lit = cpp_literal(x) if base == "f32" else (f"{x}u" if base.startswith("u") else f"({x})")
                if base == "i32" and x == -2**31:
                    lit = "INT32_MIN"
                w(f"      bad += ({acc} != ({TYPES[base][2]}){lit});")
        w("      break;")
        w("    }")
    w("    default: break;")
    w("  }")
    w("  return bad;")
    w("}")
    w("")
    w("}  // namespace golden")
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------ main
def outputs(spec: dict) -> dict[Path, str]:
    vectors = make_vectors(spec)
    return {
        OUT_CPP: emit_cpp(spec),
        OUT_PY: emit_py(spec),
        OUT_VECTORS: json.dumps({"schema_hash": f"0x{schema_hash(spec):08X}",
                                 "check": spec["protocol"]["check"],
                                 "note": "frame_hex is the complete wire frame: COBS(header|payload), the CRC-32 of "
                                         "those bytes in 5 bytes of 7 bits (bit 7 set), then 0x00",
                                 "vectors": vectors}, indent=1) + "\n",
        OUT_CPP_VECTORS: emit_cpp_vectors(spec, vectors),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a generated file is stale")
    args = ap.parse_args(argv)
    spec = load()
    stale = []
    for path, text in outputs(spec).items():
        old = path.read_text() if path.exists() else None
        if old != text:
            stale.append(path.relative_to(ROOT))
            if not args.check:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text)
    if args.check:
        if stale:
            print("stale generated protocol files (run python protocol/gen.py):", *stale, sep="\n  ")
            return 1
        print(f"protocol files up to date (schema 0x{schema_hash(spec):08X})")
        return 0
    for p in stale:
        print(f"wrote {p}")
    print(f"schema hash 0x{schema_hash(spec):08X}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
