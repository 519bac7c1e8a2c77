"""The AVR-only assembly of the firmware run on the chip under simavr against plain references,
each by a small program of firmware/test/avr/ that prints PASS <n> or its first failure:
- fixed_point_check.cpp: the multiplies and the saturating 16-bit sum and difference of
  firmware/core/control/fixed_point.h (the control tick) against the compiler's own 64-bit product
  and 32-bit arithmetic: edge values, every 16-bit a, random pairs;
- frame_check.cpp: the check's 7-bit groups (firmware/core/link/frame.h), the CRC-32 and the
  one-pass COBS + CRC encoder (firmware/avr/crc32_avr.cpp) against the groups' definition, a
  bitwise CRC, the published check value, and cobs_encode followed by crc32_update;
- pid_check.cpp: the PID (firmware/core/control/pid.cpp), whose tick path uses that assembly,
  against its plain-C reference (firmware/test/pid_reference.h), bit for bit over random steps;
- joint_check.cpp: Joint::update(), whose usual tick is firmware/avr/joint_update.S, against the
  C++ Joint::update_general(), bit for bit (the PWM and every byte of the joint) over random
  configurations, commands and inputs, with at least the given number of usual ticks."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.avr

CHECKS = {
    # program: (the firmware sources it links, the least number of cases it must report)
    "fixed_point_check.cpp": ((), 2 * 65536 + 8 * 2 * 65536),
    "frame_check.cpp": (("avr/crc32_avr.cpp", "core/link/cobs.cpp"), 5000),
    "pid_check.cpp": (("core/control/pid.cpp",), 60 * 400),
    "joint_check.cpp": (("core/control/joint.cpp", "core/control/pid.cpp", "core/control/filter.cpp",
                         "core/control/torque_model.cpp", "avr/joint_update.S"), 27000),
}


@pytest.mark.parametrize("program", sorted(CHECKS))
def test_the_assembly_equals_its_reference_on_the_chip(program, tmp_path):
    gxx, sim = shutil.which("avr-g++"), shutil.which("simavr")
    if not gxx or not sim:
        pytest.fail("needs gcc-avr, avr-libc and simavr (Debian packages)", pytrace=False)
    sources, least = CHECKS[program]
    fw = ROOT / "firmware"
    elf = tmp_path / (program + ".elf")
    subprocess.run([gxx, "-mmcu=atmega2560", "-Os", "-std=gnu++11", "-I", str(fw), str(fw / "test" / "avr" / program),
                    *(str(fw / s) for s in sources), "-o", str(elf)], check=True)
    # The program sleeps with interrupts off when it is done: simavr then exits by itself.
    p = subprocess.run([sim, "-m", "atmega2560", "-f", "16000000", str(elf)], capture_output=True, text=True,
                       timeout=240)
    text = re.sub(r"\x1b\[[0-9;]*m", "", p.stdout + p.stderr)
    m = re.search(r"(PASS \d+|FAIL[^\n]*)", text)
    assert m, text[-2000:]
    assert m.group(1).startswith("PASS"), m.group(1)
    assert int(m.group(1).split()[1]) >= least
