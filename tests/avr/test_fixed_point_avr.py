"""The AVR-only inline assembly of firmware/core/control/fixed_point.h (the 16x32 multiplies of
the control tick) run on the chip under simavr against the compiler's own 64-bit product
(firmware/test/avr/fixed_point_check.cpp): edge values, every 16-bit a, random pairs."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.avr


def test_the_inline_multiplies_equal_the_compilers_product(tmp_path):
    gxx, sim = shutil.which("avr-g++"), shutil.which("simavr")
    if not gxx or not sim:
        pytest.fail("needs gcc-avr, avr-libc and simavr (Debian packages)", pytrace=False)
    elf = tmp_path / "fixed_point_check.elf"
    subprocess.run([gxx, "-mmcu=atmega2560", "-Os", "-std=gnu++11", "-I", str(ROOT / "firmware"),
                    str(ROOT / "firmware" / "test" / "avr" / "fixed_point_check.cpp"), "-o", str(elf)], check=True)
    # The program sleeps with interrupts off when it is done: simavr then exits by itself.
    p = subprocess.run([sim, "-m", "atmega2560", "-f", "16000000", str(elf)], capture_output=True, text=True,
                       timeout=240)
    text = re.sub(r"\x1b\[[0-9;]*m", "", p.stdout + p.stderr)
    m = re.search(r"(PASS \d+|FAIL[^\n]*)", text)
    assert m, text[-2000:]
    assert m.group(1).startswith("PASS"), m.group(1)
    assert int(m.group(1).split()[1]) > 2 * 65536
