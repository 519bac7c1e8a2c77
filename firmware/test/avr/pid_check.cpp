// pid_check.cpp — the firmware's PID (core/control/pid.cpp, its tick path in the AVR's inline
// assembly: 16-bit gains, the derivative filter by a product, the overflow-flag branches) run on
// the chip (under simavr) against the reference PID of firmware/test/pid_reference.h in plain C,
// bit for bit: random gains, limits and derivative filters, inputs across the whole int16 range,
// late ticks, races that need the derivative's 17-bit path, and preload/track/reset/restart/
// configure between the updates (firmware/test/pid_random_steps.h). test_pid.cpp does the same
// natively, where none of the assembly runs. Prints "PASS <n>" or the first difference on
// USART0, then sleeps. Built and run by tests/avr/test_asm_on_chip_avr.py.
#include <stdint.h>
#include <stdio.h>

#include "chip_check.h"
#include "core/control/pid.h"
#include "test/pid_random_steps.h"

namespace {

uint32_t n = 0;

bool run() {
  bool passed = true;
  n = synhand::test::compare_pid_random_steps(0x0BADC0DEu, 60, 400, [&passed](const synhand::test::PidStepMismatch& m) {
    fprintf(chip_check::out(), "FAIL case %u step %u: output %d want %d, integrator %ld want %ld\n", m.case_index, m.step,
            m.output, m.want_output, static_cast<long>(m.integrator), static_cast<long>(m.want_integrator));
    passed = false;
    return false;
  });
  return passed;
}

}  // namespace

int main() {
  const bool passed = run();  // before n is read
  chip_check::finish(passed, n);
}
