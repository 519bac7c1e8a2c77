// cycle_markers.h — optional GPIOR0 event codes for exact timing under a simulator (config.h).
//
// A harness that logs each write to GPIOR0 with the cycle counter can time every firmware pass
// and every ISR of this layer. The codes are written after the compiler's ISR prologue and
// before its epilogue; docs/avr.md lists the prologue/epilogue cycles to add. Arduino's Timer0
// overflow ISR (millis) is not marked: it lives in the Arduino core. ISRs never nest here,
// so an ISR's pair always appears between the markers of whatever it interrupted.
#pragma once
#include <avr/io.h>

#include "avr/config.h"
#include "core/hal.h"

namespace synhand {
namespace avr {

enum CycleMark : uint8_t {
  MARK_IDLE = 0x00,
  MARK_POLL_BEGIN = 0x01,  // Firmware::poll() (a control tick runs inside some of them)
  MARK_POLL_END = 0x02,
  // 0x03..0x0B: the core's HalTrace marks (tick, telemetry, a frame's end, a command, a joint's
  // update), written by AvrHal::trace() or inline (SYNHAND_TRACE_INLINE)
  MARK_UART_RX_BEGIN = 0x10,
  MARK_UART_RX_END = 0x11,
  MARK_UART_TX_BEGIN = 0x12,
  MARK_UART_TX_END = 0x13,
  MARK_ENCODER_BEGIN = 0x20,
  MARK_ENCODER_END = 0x21,
  MARK_ADC_BEGIN = 0x30,
  MARK_ADC_END = 0x31,
  MARK_WATCHDOG = 0x40,    // the watchdog expired; a reset follows
};

}  // namespace avr
}  // namespace synhand

#define SYNHAND_MARK(code) SYNHAND_TRACE_INLINE(code)
