// hal.h — the hardware interface the portable firmware core talks to.
//
// Everything that touches a register lives behind this interface, so the same core runs
// on the ATmega2560 (firmware/avr/), in the native simulator (sim/board/) and in unit
// tests (firmware/test/fake_hal.h). Names say what a call does, not which pin it uses;
// the pin maps live in firmware/boards/. Time is never read here by the control code:
// the scheduler reads micros() once per pass and passes it down.
#pragma once
#include <stdint.h>

// A HalTrace mark written inline, for the places where Hal::trace's virtual call would disturb
// what it times (a joint's update, inside the tick): on the AVR image built with cycle markers
// (SYNHAND_CYCLE_MARKERS, firmware/avr/config.h) a write of the code to GPIOR0, the register the
// harness logs (firmware/avr/cycle_markers.h writes its own marks with it); elsewhere nothing.
#if defined(__AVR__) && defined(SYNHAND_CYCLE_MARKERS) && SYNHAND_CYCLE_MARKERS
#include <avr/io.h>
#define SYNHAND_TRACE_INLINE(code) (GPIOR0 = (code))
#else
#define SYNHAND_TRACE_INLINE(code) ((void)0)
#endif

namespace synhand {

// Why the board last reset (reported in HELLO). Values are protocol enum ResetCause.
enum HalResetCause : uint8_t {
  HAL_RESET_UNKNOWN = 0,
  HAL_RESET_POWER_ON = 1,
  HAL_RESET_EXTERNAL = 2,   // reset pin: auto-reset on port open, reset button
  HAL_RESET_BROWN_OUT = 3,
  HAL_RESET_WATCHDOG = 4,   // hardware watchdog expired unasked: the firmware hung
  HAL_RESET_JTAG = 5,
  HAL_RESET_REBOOT = 6,     // the reset reboot() asked for (through the watchdog)
};

enum HalTrace : uint8_t {
  HAL_TRACE_TICK_BEGIN = 0x03,  // the 1 kHz control tick (inside a poll pass)
  HAL_TRACE_TICK_END = 0x04,
  HAL_TRACE_TELEMETRY_BEGIN = 0x05,
  HAL_TRACE_TELEMETRY_END = 0x06,
  // A point mark: a telemetry frame is queued. With the telemetry spans of its pieces (its
  // snapshot at the tick, the frame between the ticks) since the one before, the frame's cost.
  HAL_TRACE_STREAM_FRAME_DONE = 0x07,
  // A valid command frame: its handler and its reply (Link::poll), what kCommandSlackUs covers.
  HAL_TRACE_COMMAND_BEGIN = 0x08,
  HAL_TRACE_COMMAND_END = 0x09,
  // One DC joint's update in the tick (Joint::update: its loop, filter, torque model, limits),
  // marked inline (SYNHAND_TRACE_INLINE) on the AVR, not through trace().
  HAL_TRACE_JOINT_BEGIN = 0x0A,
  HAL_TRACE_JOINT_END = 0x0B,
};

class Hal {
 public:
  // ---- clock ----
  // Free-running microsecond clock; wraps every 71.6 minutes (callers use unsigned
  // differences).
  virtual uint32_t micros() = 0;

  // ---- serial link to the host ----
  // Returns the next received byte, or -1 when none is waiting.
  virtual int16_t serial_read() = 0;
  // Up to max received bytes into dst, stopping after the first 0x00 (a frame's delimiter);
  // returns how many. One call for a command frame instead of one a byte (the AVR's override:
  // one critical section and a copy loop, ~12 cycles a byte where serial_read costs ~90).
  virtual uint8_t serial_read_frame(uint8_t* dst, uint8_t max) {
    uint8_t n = 0;
    while (n < max) {
      const int16_t c = serial_read();
      if (c < 0) break;
      dst[n++] = static_cast<uint8_t>(c);
      if (c == 0) break;
    }
    return n;
  }
  // Queues up to n bytes for sending; returns how many were accepted (never blocks).
  virtual uint16_t serial_write(const uint8_t* data, uint16_t n) = 0;
  // Bytes that serial_write() would accept right now.
  virtual uint16_t serial_tx_free() = 0;
  // Room for n bytes in the transmit buffer, contiguous, for a sender that writes a frame in
  // place instead of copying it in, with at least `spare` bytes more free behind them; nullptr
  // when fewer than n + spare are free or the HAL has no such room (the sender then uses
  // serial_write). Nothing written there is sent before serial_tx_commit.
  virtual uint8_t* serial_tx_claim(uint16_t n, uint16_t spare) {
    (void)n;
    (void)spare;
    return nullptr;
  }
  // Queues the first n bytes of the last claim (n no more than claimed).
  virtual void serial_tx_commit(uint16_t n) { (void)n; }
  // Received bytes lost to a full receive buffer since the last call (then reset to 0).
  virtual uint16_t serial_rx_dropped() = 0;

  // ---- motor drivers (TB9051FTG channels, 0..kMaxDcJoints-1) ----
  // duty: -kPwmMax..kPwmMax, sign is direction. Applied at the next PWM period.
  virtual void motor_set(uint8_t ch, int16_t duty) = 0;
  virtual void motor_enable(uint8_t ch, bool on) = 0;
  // The driver's DIAG line: false while the driver reports a fault (over-current,
  // over-temperature, under-voltage).
  virtual bool motor_diag_ok(uint8_t ch) = 0;

  // ---- sensors ----
  // Quadrature count (x4 decoding) since boot, and invalid transitions seen.
  virtual int32_t encoder_count(uint8_t ch) = 0;
  virtual uint16_t encoder_invalid(uint8_t ch) = 0;
  // Latest current-sense ADC reading of a motor channel, 0..1023 (AVCC = 5 V;
  // TB9051FTG: 500 mV/A).
  virtual uint16_t adc_current(uint8_t ch) = 0;
  // Latest ADXL335 ADC reading, axis 0..5 = wrist x,y,z then object x,y,z.
  virtual uint16_t adc_accel(uint8_t axis) = 0;
  // Whether this board carries the accelerometers.
  virtual bool has_accel() = 0;

  // ---- servos (SG90, 50 Hz) ----
  virtual void servo_set_pulse_us(uint8_t ch, uint16_t pulse_us) = 0;

  // ---- EEPROM (4096 bytes), byte-wise and non-blocking ----
  // A write takes ~3.3 ms on the chip; eeprom_ready() is false until it has finished.
  virtual bool eeprom_ready() = 0;
  virtual uint8_t eeprom_read(uint16_t addr) = 0;
  // Starts writing one byte; only call when eeprom_ready().
  virtual void eeprom_write(uint16_t addr, uint8_t value) = 0;

  // ---- watchdog and reset ----
  virtual void watchdog_kick() = 0;
  // Resets the board through the hardware watchdog; does not return on a board.
  virtual void reboot() = 0;
  virtual uint8_t reset_cause() = 0;  // HalResetCause

  // ---- timing ----
  // Marks a point of the firmware's work (HalTrace) for exact timing under a simulator; the
  // board writes it to GPIOR0 when built with cycle markers, everything else ignores it.
  virtual void trace(uint8_t mark) { (void)mark; }

 protected:
  ~Hal() {}
};

}  // namespace synhand
