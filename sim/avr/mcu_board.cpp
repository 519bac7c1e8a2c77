// mcu_board.cpp — loading an image into simavr and wiring its registers and pins to the plant.
#include "mcu_board.h"

#include <string.h>
#include <unistd.h>

#include <algorithm>

extern "C" {
#include <simavr/avr_adc.h>
#include <simavr/avr_eeprom.h>
#include <simavr/avr_extint.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
}

#include "plant/world.h"
#include "regs.h"

namespace synhand {
namespace simavr {

namespace {

const uint64_t kFcpu = 16000000;
const uint8_t kPaint = 0xA5;
const uint32_t kDataSpace = 0x800000;  // where avr-gcc puts SRAM in the ELF's address space
const uint16_t kSpl = 0x5D;             // SPL/SPH (avr/common.h, not in the iom2560.h table)

// Plant Gray order for increasing count (sim/plant/encoder.cpp): A leads B.
const uint8_t kPhaseA[4] = {0, 1, 1, 0};
const uint8_t kPhaseB[4] = {0, 0, 1, 1};
int phase_of(bool a, bool b) { return a ? (b ? 2 : 1) : (b ? 3 : 0); }

// avr->reset carries no user pointer: the two boards are found by their core.
McuBoard* g_boards[4];
avr_t* g_cores[4];

void no_sleep(avr_t*, avr_cycle_count_t) {}

bool bit_of(const avr_t* avr, uint16_t reg, uint8_t bit) { return reg && ((avr->data[reg] >> bit) & 1); }
uint16_t reg16(const avr_t* avr, uint16_t lo) { return static_cast<uint16_t>(avr->data[lo] | (avr->data[lo + 1] << 8)); }

}  // namespace

McuBoard::McuBoard(const BoardPins& pins, plant::World* world, const BoardOptions& opt)
    : pins_(pins), world_(world), opt_(opt), rng_(opt.seed * 2 + static_cast<uint64_t>(pins.plant_board) + 1) {
  for (int& s : adc_source_) s = -1;
}

McuBoard::~McuBoard() {
  if (!profile_.empty()) {
    // "word-address cycles" lines; tools/profile_avr.py folds them into functions with avr-nm.
    FILE* f = fopen(opt_.profile_path.c_str(), "w");
    if (f) {
      for (size_t a = 0; a < profile_.size(); ++a)
        if (profile_[a]) fprintf(f, "%zx %llu\n", a * 2, static_cast<unsigned long long>(profile_[a]));
      fclose(f);
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (g_boards[i] == this) {
      g_boards[i] = nullptr;
      g_cores[i] = nullptr;
    }
  }
  if (avr_) {
    avr_terminate(avr_);
    free(avr_);
  }
}

uint64_t McuBoard::cycle() const { return avr_->cycle; }

bool McuBoard::load(std::string* err) {
  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  // elf_read_firmware reports what it loaded on stdout, which carries the harness's own
  // protocol (ports, replies): send it to stderr instead.
  fflush(stdout);
  const int saved = dup(1);
  dup2(2, 1);
  const int r = elf_read_firmware(opt_.elf.c_str(), &fw);
  fflush(stdout);
  dup2(saved, 1);
  close(saved);
  if (r != 0) {
    *err = "cannot read " + opt_.elf;
    return false;
  }
  avr_ = avr_make_mcu_by_name("atmega2560");
  if (!avr_) {
    *err = "this simavr has no atmega2560 core";
    return false;
  }
  avr_init(avr_);
  avr_->frequency = kFcpu;
  // The ADC is fed millivolts against these (docs/avr.md: AVCC = 5 V on the Mega).
  avr_->vcc = avr_->avcc = avr_->aref = 5000;
  avr_->log = LOG_ERROR;
  avr_load_firmware(avr_, &fw);
  avr_->frequency = kFcpu;
  avr_->avcc = avr_->aref = 5000;

  for (uint32_t i = 0; i < fw.symbolcount; ++i) {
    const avr_symbol_t* s = fw.symbol[i];
    if (!strcmp(s->symbol, "_end") || (!heap_start_ && !strcmp(s->symbol, "__bss_end"))) {
      if (s->addr >= kDataSpace) heap_start_ = static_cast<uint16_t>(s->addr - kDataSpace);
    }
  }

  for (int i = 0; i < 4; ++i) {
    if (!g_boards[i]) {
      g_boards[i] = this;
      g_cores[i] = avr_;
      break;
    }
  }
  core_reset_ = avr_->reset;
  avr_->reset = &McuBoard::on_avr_reset;
  // A busy-waiting firmware must not make the harness sleep: time is paced outside.
  avr_->sleep = no_sleep;

  // ---- UART0 ----
  uart_in_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart_out, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_uart_xon, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_uart_xoff, this);

  // ---- ADC ----
  for (int c = 0; c < 8; ++c) adc_in_[c] = avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + c);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER), on_adc_trigger, this);
  for (int ch = 0; ch < 4; ++ch) adc_source_[pins_.driver_adc[ch] & 15] = ch;
  bool used[16] = {};
  for (int s = 0; s < pins_.adc_slots; ++s) {
    const int c = pins_.adc_channels[s] & 15;
    used[c] = true;
    if (pins_.has_accel && pins_.adc_accel0 >= 0 && s >= pins_.adc_accel0 && s < pins_.adc_accel0 + plant::kAccelAxes)
      adc_source_[c] = 16 + (s - pins_.adc_accel0);
  }
  bool high_channels = false;
  for (int c = 8; c < 16; ++c) high_channels = high_channels || used[c];
  if (high_channels) {
    // simavr 1.6 keeps values for ADC0..7 only: a conversion of ADC8..15 would read past its
    // array. Those mux settings are pointed at a channel the board leaves unused, carrying the
    // real channel in the (for single-ended inputs unused) `diff` field; the trigger hook then
    // loads that spare slot with the real channel's voltage just before the conversion.
    for (int c = 7; c >= 0 && adc_spare_ < 0; --c) {
      if (!used[c]) adc_spare_ = c;
    }
    if (adc_spare_ < 0) {
      *err = std::string(pins_.name) + ": every ADC channel 0..7 is in use; none left to carry channels 8..15";
      return false;
    }
    bool patched = false;
    for (avr_io_t* io = avr_->io_port; io; io = io->next) {
      if (!io->kind || strcmp(io->kind, "adc") != 0) continue;
      avr_adc_t* adc = reinterpret_cast<avr_adc_t*>(io);
      for (int k = 0; k < 8; ++k) {
        avr_adc_mux_t& m = adc->muxmode[0x20 + k];  // MUX5:0 = 1 0 0 k: ADC8+k single-ended
        if (m.kind != ADC_MUX_SINGLE) continue;
        m.diff = 8 + k;
        m.src = static_cast<unsigned>(adc_spare_);
      }
      patched = true;
    }
    if (!patched) {
      *err = "simavr's ADC module was not found";
      return false;
    }
  }

  // ---- GPIOR0 markers ----
  avr_register_io_write(avr_, kMcu.gpior0, on_gpior0, this);
  // The core's interrupt state (the vector running, 0 after its reti): what the markers' spans
  // subtract as ISR time, vector to reti.
  avr_irq_register_notify(avr_get_interrupt_irq(avr_, AVR_INT_ANY) + AVR_INT_IRQ_RUNNING, on_interrupt_running, this);

  // ---- EEPROM: the file replaces what the ELF's .eeprom section loaded ----
  // The module's own buffer (the ioctls copy): it is what the firmware reads and writes.
  for (avr_io_t* io = avr_->io_port; io; io = io->next) {
    if (io->kind && !strcmp(io->kind, "eeprom")) {
      avr_eeprom_t* e = reinterpret_cast<avr_eeprom_t*>(io);
      eeprom_ = e->eeprom;
      eeprom_size_ = e->size;
    }
  }
  if (!eeprom_) {
    *err = "simavr's EEPROM module was not found";
    return false;
  }
  cell_writes_.assign(kMcu.e2end + 1, 0);
  if (eeprom_ && !opt_.eeprom_path.empty()) {
    FILE* f = fopen(opt_.eeprom_path.c_str(), "rb");
    if (f) {
      std::vector<uint8_t> buf(eeprom_size_, 0xFF);
      const size_t n = fread(buf.data(), 1, buf.size(), f);
      fclose(f);
      memcpy(eeprom_, buf.data(), std::min(n, buf.size()));
    }
  }
  const int eecr_io = AVR_DATA_TO_IO(kMcu.eecr);
  eecr_write_ = avr_->io[eecr_io].w.c;
  eecr_param_ = avr_->io[eecr_io].w.param;
  avr_->io[eecr_io].w.c = on_eecr;
  avr_->io[eecr_io].w.param = this;

  // ---- input pins: encoders and DIAG lines ----
  // simavr 1.6's atmega2560 wires the pin-change interrupt of port B only (PCINT0); PCINT1
  // (port J) and PCINT2 (port K, the fingers board's encoders) never fire. The encoder port's
  // ioport gets the vector the pin map names, with the datasheet's PCICR/PCIFR bits and its
  // PCMSK register, which is all simavr's port code needs to raise it on a pin change.
  if (!wire_pin_change_interrupt(err)) return false;
  for (int ch = 0; ch < pins_.n_dc; ++ch) {
    drive_pin(Pin{pins_.enc_port, pins_.enc_a[ch]}, world_->encoder_a(pins_.plant_board, ch));
    drive_pin(Pin{pins_.enc_port, pins_.enc_b[ch]}, world_->encoder_b(pins_.plant_board, ch));
    enc_[ch].phase = phase_of(world_->encoder_a(pins_.plant_board, ch), world_->encoder_b(pins_.plant_board, ch));
    enc_[ch].count = world_->encoder_count(pins_.plant_board, ch);
  }
  for (int ch = 0; ch < 4; ++ch) drive_pin(pins_.driver[ch].diag, world_->diag_ok(pins_.plant_board, ch));

  configure_core();
  paint_stack();
  // First start: power-on (RAM is fresh, so the firmware finds no .noinit tag either).
  avr_->data[kMcu.mcusr] = static_cast<uint8_t>(1u << kMcu.porf_bit);
  ++resets_[1];
  return true;
}

bool McuBoard::wire_pin_change_interrupt(std::string* err) {
  avr_ioport_t* port = nullptr;
  for (avr_io_t* io = avr_->io_port; io; io = io->next) {
    if (io->kind && !strcmp(io->kind, "port") && reinterpret_cast<avr_ioport_t*>(io)->name == pins_.enc_port)
      port = reinterpret_cast<avr_ioport_t*>(io);
  }
  if (!port) {
    *err = std::string("no port ") + pins_.enc_port + " in simavr's atmega2560";
    return false;
  }
  if (port->r_pcint) {
    if (port->r_pcint != pins_.enc_pcmsk || port->pcint.vector != pins_.enc_vector) {
      *err = std::string("simavr wires port ") + pins_.enc_port + "'s pin-change interrupt differently from the pin map";
      return false;
    }
    return true;
  }
  for (int i = 0; i < avr_->interrupts.vector_count; ++i) {
    if (avr_->interrupts.vector[i] && avr_->interrupts.vector[i]->vector == pins_.enc_vector) {
      *err = "the encoder port's pin-change vector is already taken in simavr";
      return false;
    }
  }
  port->r_pcint = pins_.enc_pcmsk;
  port->pcint.vector = pins_.enc_vector;
  port->pcint.enable.reg = kMcu.pcicr;
  port->pcint.enable.bit = pins_.enc_pcie_bit;
  port->pcint.enable.mask = 1;
  port->pcint.raised.reg = kMcu.pcifr;
  port->pcint.raised.bit = pins_.enc_pcie_bit;  // PCIFn sits at PCIEn's position
  port->pcint.raised.mask = 1;
  avr_register_vector(avr_, &port->pcint);
  pcint_wired_ = true;
  return true;
}

void McuBoard::configure_core() {
  // The UART's defaults echo to stdout and usleep() on every status poll.
  uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  // simavr re-checks a low INTn pin in level mode on every cycle even when INTn is masked (a
  // 5x slow-down). With strict level triggering off it evaluates the level on pin changes only;
  // the images enable no INTn, so nothing they can observe changes.
  if (!opt_.strict_level_int) {
    for (uint8_t i = 0; i < EXTINT_COUNT; ++i) avr_extint_set_strict_lvl_trig(avr_, i, 0);
  }
  avr_->sleep = no_sleep;
}

// ---------------------------------------------------------------- running

void McuBoard::run_until(uint64_t cycle) {
  if (!opt_.profile_path.empty() && profile_.empty()) profile_.assign(128 * 1024, 0);
  while (avr_->cycle < cycle) {
    // A flat profile for finding where the firmware's cycles go (harness --profile).
    int s;
    if (profile_.empty()) {
      s = avr_run(avr_);
    } else {
      const uint32_t pc = avr_->pc;
      const uint64_t c0 = avr_->cycle;
      // The span state before the instruction: a marker write counts in the span it closes.
      const bool counted = opt_.profile_span < 0 || (markers_.is_open(opt_.profile_span) && !markers_.in_isr());
      s = avr_run(avr_);
      if (counted) profile_[(pc >> 1) & 0x1FFFF] += avr_->cycle - c0;
    }
    if (s == cpu_Done || s == cpu_Crashed) {
      // A crashed core stays down until reset, as a board whose firmware ran off.
      avr_->cycle = cycle;
      return;
    }
  }
}

bool McuBoard::out_level(const Pin& p) const {
  if (!p.port) return false;
  const uint16_t pr = pin_reg(p.port);
  if (!bit_of(avr_, static_cast<uint16_t>(pr + 1), p.bit)) return false;  // an input: the driver's pull-down
  return bit_of(avr_, static_cast<uint16_t>(pr + 2), p.bit);
}

int16_t McuBoard::pwm_permille(const Pin& pin, uint16_t ocr) const {
  int unit = 0;
  const int t = timer_of_ocr(ocr, &unit);
  const uint16_t pr = pin_reg(pin.port);
  if (t < 0 || !pr || !bit_of(avr_, static_cast<uint16_t>(pr + 1), pin.bit)) return 0;
  const Timer16& tm = kMcu.timer[t];
  const uint8_t a = avr_->data[tm.tccra], b = avr_->data[tm.tccrb];
  const int com = (a >> (6 - 2 * unit)) & 3;
  const int wgm = ((b >> 3) & 3) << 2 | (a & 3);
  const bool running = (b & 7) != 0;
  const bool port_high = bit_of(avr_, static_cast<uint16_t>(pr + 2), pin.bit);
  if (!running || com < 2) return port_high ? 1000 : 0;
  uint32_t top;
  switch (wgm) {
    case 1: case 5: top = 0xFF; break;
    case 2: case 6: top = 0x1FF; break;
    case 3: case 7: top = 0x3FF; break;
    case 8: case 10: case 14: top = reg16(avr_, tm.icr); break;
    case 9: case 11: case 15: top = reg16(avr_, tm.ocr[0]); break;
    default: return port_high ? 1000 : 0;  // no PWM in normal/CTC modes
  }
  if (top == 0) return 0;
  const uint32_t v = reg16(avr_, ocr);
  const bool fast = wgm == 5 || wgm == 6 || wgm == 7 || wgm == 14 || wgm == 15;
  // Phase-correct: high while TCNT < OCR, OCR/TOP of the period. Fast: BOTTOM..OCR, (OCR+1)/(TOP+1).
  uint32_t d = fast ? ((v >= top ? top : v) + 1) * 1000u / (top + 1) : (v >= top ? 1000u : (v * 1000u + top / 2) / top);
  if (com == 3) d = 1000u - d;
  return static_cast<int16_t>(d);
}

uint16_t McuBoard::servo_pulse_us(const ServoPins& s) const {
  int unit = 0;
  const int t = timer_of_ocr(s.ocr, &unit);
  if (t < 0 || !s.pin.port) return 0;
  const uint16_t pr = pin_reg(s.pin.port);
  if (!bit_of(avr_, static_cast<uint16_t>(pr + 1), s.pin.bit)) return 0;
  const Timer16& tm = kMcu.timer[t];
  const uint8_t a = avr_->data[tm.tccra], b = avr_->data[tm.tccrb];
  const int com = (a >> (6 - 2 * unit)) & 3;
  static const uint32_t kPrescale[8] = {0, 1, 8, 64, 256, 1024, 0, 0};
  const uint32_t pre = kPrescale[b & 7];
  if (com != 2 || pre == 0) return 0;  // output disconnected or timer stopped: no pulses, servo limp
  // Fast PWM: the output is high from BOTTOM through the match, OCR + 1 timer steps.
  const uint64_t ticks = static_cast<uint64_t>(reg16(avr_, s.ocr)) + 1;
  return static_cast<uint16_t>(ticks * pre * 1000000ull / kFcpu);
}

void McuBoard::apply_outputs() {
  const int b = pins_.plant_board;
  for (int ch = 0; ch < 4; ++ch) {
    const DriverPins& d = pins_.driver[ch];
    const bool en = out_level(d.en);
    const int16_t mag = pwm_permille(d.pwm, d.ocr);
    // The firmware sets DIR for a negative duty (firmware/avr/motors.cpp); the plant takes the sign.
    const int16_t duty = out_level(d.dir) ? static_cast<int16_t>(-mag) : mag;
    Drive& dr = drive_[ch];
    if (!dr.valid || dr.en != en) world_->set_enable(b, ch, en);
    if (!dr.valid || dr.duty != duty) world_->set_pwm(b, ch, duty);
    dr.valid = true;
    dr.en = en;
    dr.duty = duty;
  }
  for (int ch = 0; ch < pins_.n_servo; ++ch) {
    const uint16_t us = servo_pulse_us(pins_.servo[ch]);
    if (us != servo_us_[ch]) {
      world_->set_servo_pulse_us(b, ch, us);
      servo_us_[ch] = us;
    }
  }
}

// ---------------------------------------------------------------- input pins

McuBoard::DrivenPort* McuBoard::driven_port(char name) {
  for (int i = 0; i < n_ports_; ++i) {
    if (ports_[i].name == name) return &ports_[i];
  }
  if (n_ports_ >= 6) return nullptr;
  DrivenPort& p = ports_[n_ports_];
  p.name = name;
  for (avr_io_t* io = avr_->io_port; io; io = io->next) {
    if (io->kind && !strcmp(io->kind, "port") && reinterpret_cast<avr_ioport_t*>(io)->name == name)
      p.port = reinterpret_cast<avr_ioport_t*>(io);
  }
  for (int bit = 0; bit < 8; ++bit) p.irq[bit] = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ(name), bit);
  if (!p.port || !p.irq[0]) return nullptr;
  ++n_ports_;
  return &p;
}

void McuBoard::drive_pin(const Pin& pin, bool level) {
  if (!pin.port) return;
  DrivenPort* p = driven_port(pin.port);
  if (!p) return;
  const uint8_t m = static_cast<uint8_t>(1u << pin.bit);
  const bool first = !(p->mask & m);
  if (!first && ((p->value & m) != 0) == level) return;
  p->mask |= m;
  p->value = static_cast<uint8_t>(level ? (p->value | m) : (p->value & ~m));
  // simavr turns an enabled pull-up into a high PINx bit whatever drives the pin, unless the
  // port's `external` state claims the pin: then our level stands, as a push-pull sensor's would.
  p->port->external.pull_mask = p->mask;
  p->port->external.pull_value = p->value;
  if (first) p->irq[pin.bit]->value = level ? 0 : 1;  // the IRQ filters repeats: make this one count
  avr_raise_irq(p->irq[pin.bit], level ? 1 : 0);
}

void McuBoard::force_driven_pins() {
  // After a reset simavr clears PINx while the pin IRQs keep their last value; raising the same
  // value again would be filtered, so each line is flipped in the IRQ only and raised back.
  for (int i = 0; i < n_ports_; ++i) {
    DrivenPort& p = ports_[i];
    for (int bit = 0; bit < 8; ++bit) {
      if (!(p.mask & (1u << bit))) continue;
      const uint32_t level = (p.value >> bit) & 1;
      p.irq[bit]->value = level ^ 1;
      avr_raise_irq(p.irq[bit], level);
    }
  }
}

void McuBoard::set_encoder_phase(int ch, int phase) {
  enc_[ch].phase = phase;
  drive_pin(Pin{pins_.enc_port, pins_.enc_a[ch]}, kPhaseA[phase] != 0);
  drive_pin(Pin{pins_.enc_port, pins_.enc_b[ch]}, kPhaseB[phase] != 0);
}

void McuBoard::update_inputs(uint64_t slice_cycles) {
  const int b = pins_.plant_board;
  for (int ch = 0; ch < 4; ++ch) drive_pin(pins_.driver[ch].diag, world_->diag_ok(b, ch));
  const uint64_t now = avr_->cycle;
  bool any = false;
  for (int ch = 0; ch < pins_.n_dc; ++ch) {
    Encoder& e = enc_[ch];
    // Steps left over from the last slice (only if the core ran short of it) go out now.
    while (e.pending > 0) {
      set_encoder_phase(ch, (e.phase + e.dir + 4) & 3);
      --e.pending;
    }
    const int32_t count = world_->encoder_count(b, ch);
    const int target = phase_of(world_->encoder_a(b, ch), world_->encoder_b(b, ch));
    const int32_t d = count - e.count;
    e.count = count;
    const int32_t n = d < 0 ? -d : d;
    if (d != 0 && (((e.phase + d) % 4 + 4) % 4) == target && static_cast<uint64_t>(n) * 16 <= slice_cycles) {
      // The plant moved |d| counts during the slice: replay them as single edges spread over
      // the next slice, so the decoder sees every step as it would on the wires (one slice late).
      e.pending = static_cast<int>(n);
      e.dir = d > 0 ? 1 : -1;
      e.interval = slice_cycles / static_cast<uint64_t>(n);
      e.next_due = now + e.interval / 2;
      any = true;
    } else if (target != e.phase) {
      // A jump the count does not explain (cable pulled or reconnected): the lines change together.
      set_encoder_phase(ch, target);
    }
  }
  if (any) schedule_encoder_timer();
}

void McuBoard::schedule_encoder_timer() {
  uint64_t next = UINT64_MAX;
  for (int ch = 0; ch < pins_.n_dc; ++ch) {
    if (enc_[ch].pending > 0) next = std::min(next, enc_[ch].next_due);
  }
  if (next == UINT64_MAX) return;
  avr_cycle_timer_cancel(avr_, on_encoder_timer, this);
  const uint64_t now = avr_->cycle;
  avr_cycle_timer_register(avr_, next > now ? next - now : 1, on_encoder_timer, this);
}

uint64_t McuBoard::on_encoder_timer(avr_t* avr, uint64_t when, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  uint64_t next = UINT64_MAX;
  for (int ch = 0; ch < self->pins_.n_dc; ++ch) {
    Encoder& e = self->enc_[ch];
    if (e.pending > 0 && e.next_due <= when) {
      self->set_encoder_phase(ch, (e.phase + e.dir + 4) & 3);
      --e.pending;
      e.next_due += e.interval;
    }
    if (e.pending > 0) next = std::min(next, e.next_due);
  }
  (void)avr;
  return next == UINT64_MAX ? 0 : std::max(next, when + 1);
}

// ---------------------------------------------------------------- UART

void McuBoard::on_uart_out(avr_irq_t*, uint32_t v, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  uint8_t b = static_cast<uint8_t>(v);
  ++self->tx_bytes_;
  if (self->board_frames_.push(b, self->avr_->cycle)) {
    const uint8_t id = self->board_frames_.id();
    // Replies (0x80..0x8F) answer the command with the same seq; streams count on their own.
    if (id >= 0x80 && id < 0x90) {
      auto it = self->pending_cmds_.find(self->board_frames_.seq());
      if (it != self->pending_cmds_.end()) {
        self->rtt_.add(self->avr_->cycle - it->second);
        self->pending_cmds_.erase(it);
      }
    }
  }
  const Noise& n = self->noise_;
  if (n.drop > 0 && self->uniform() < n.drop) return;
  if (n.corrupt > 0 && self->uniform() < n.corrupt) b ^= static_cast<uint8_t>(1u << (self->rng_next() % 8));
  const int copies = (n.duplicate > 0 && self->uniform() < n.duplicate) ? 2 : 1;
  for (int c = 0; c < copies; ++c) self->bridge_.send(&b, 1);
}

void McuBoard::on_uart_xon(avr_irq_t*, uint32_t, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  self->xoff_ = false;
  self->feed_uart();
}

void McuBoard::on_uart_xoff(avr_irq_t*, uint32_t, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  if (!self->xoff_) ++self->xoff_events_;
  self->xoff_ = true;
}

void McuBoard::feed_uart() {
  // simavr's UART takes input into a 64-byte FIFO and delivers it at the line rate; XOFF says
  // it is full. Bytes are handed over only while it accepts them, never dropped here.
  while (!xoff_ && !from_host_.empty()) {
    uint8_t b = from_host_.front();
    from_host_.pop_front();
    if (host_frames_.push(b, avr_->cycle) && host_frames_.id() < 0x80) {
      if (pending_cmds_.size() > 4096) pending_cmds_.clear();
      pending_cmds_[host_frames_.seq()] = host_frames_.first_cycle();
    }
    if (noise_.drop > 0 && uniform() < noise_.drop) continue;
    if (noise_.corrupt > 0 && uniform() < noise_.corrupt) b ^= static_cast<uint8_t>(1u << (rng_next() % 8));
    ++rx_bytes_;
    avr_raise_irq(uart_in_, b);
    // A duplicate that finds the FIFO full is lost, as the native model drops it on a full ring.
    if (noise_.duplicate > 0 && uniform() < noise_.duplicate && !xoff_) {
      ++rx_bytes_;
      avr_raise_irq(uart_in_, b);
    }
  }
}

uint64_t McuBoard::rng_next() {
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return rng_ * 0x2545F4914F6CDD1Dull;
}

double McuBoard::uniform() { return (rng_next() >> 11) * (1.0 / 9007199254740992.0); }

// ---------------------------------------------------------------- ADC

uint16_t McuBoard::adc_millivolts(int channel) const {
  const int src = adc_source_[channel & 15];
  uint32_t counts = 0;
  if (src >= 16) counts = world_->accel_adc(src - 16);
  else if (src >= 0) counts = world_->current_adc(pins_.plant_board, src);
  if (counts > 1023) counts = 1023;
  // simavr converts mV * 1024 / AVCC and truncates: rounding the millivolts up gives back
  // exactly the plant's count.
  return static_cast<uint16_t>((counts * 5000u + 1023u) / 1024u);
}

void McuBoard::on_adc_trigger(avr_irq_t*, uint32_t v, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  // The mux travels as the low 32 bits of a struct of `unsigned long` bit-fields (8 bytes here).
  avr_adc_mux_t m;
  memset(&m, 0, sizeof m);
  memcpy(&m, &v, sizeof v < sizeof m ? sizeof v : sizeof m);
  if (m.kind != ADC_MUX_SINGLE || m.src > 7) return;
  const int channel = (self->adc_spare_ >= 0 && static_cast<int>(m.src) == self->adc_spare_ && m.diff >= 8) ? m.diff : m.src;
  // The sample is taken as the conversion starts: the value the plant shows at that slice.
  avr_raise_irq(self->adc_in_[m.src], self->adc_millivolts(channel));
}

// ---------------------------------------------------------------- markers

void McuBoard::on_gpior0(avr_t* avr, uint16_t addr, uint8_t v, void* p) {
  avr->data[addr] = v;
  static_cast<McuBoard*>(p)->markers_.mark(v, avr->cycle);
}

void McuBoard::on_interrupt_running(avr_irq_t*, uint32_t vector, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  // simavr reports the reti (vector 0) from inside it, before it adds the reti's own cycles
  // (1 + 1 + the PC's bytes: 5 on the ATmega2560): those are the ISR's too, not the code's it
  // returns to.
  const uint64_t reti = vector == 0 ? 2u + self->avr_->address_size : 0u;
  self->markers_.interrupt(vector != 0, self->avr_->cycle + reti);
}

// ---------------------------------------------------------------- EEPROM

void McuBoard::on_eecr(avr_t* avr, uint16_t addr, uint8_t v, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  const uint8_t eepe = static_cast<uint8_t>(1u << kMcu.eepe_bit);
  const uint8_t eempe = static_cast<uint8_t>(1u << kMcu.eempe_bit);
  if (self->eeprom_busy_) {
    // The chip ignores EEPE while a write is in progress, and EEPE reads 1 until it is done.
    v = static_cast<uint8_t>(v & ~eepe);
    if (self->eecr_write_) self->eecr_write_(avr, addr, v, self->eecr_param_);
    avr->data[addr] |= eepe;
    return;
  }
  const bool starts = (v & eepe) && (avr->data[addr] & eempe);
  const uint16_t a = static_cast<uint16_t>((avr->data[kMcu.eearl] | (avr->data[kMcu.eearh] << 8)) & kMcu.e2end);
  if (self->eecr_write_) self->eecr_write_(avr, addr, v, self->eecr_param_);
  if (!starts) return;
  ++self->eeprom_writes_;
  ++self->cell_writes_[a];
  self->eeprom_dirty_ = true;
  if (self->opt_.eeprom_write_us) {
    // simavr wrote the byte at once; the firmware sees EEPE set for the chip's write time.
    self->eeprom_busy_ = true;
    avr->data[addr] |= eepe;
    avr_cycle_timer_register(avr, static_cast<uint64_t>(self->opt_.eeprom_write_us) * (kFcpu / 1000000), on_eeprom_done,
                             self);
  }
}

uint64_t McuBoard::on_eeprom_done(avr_t* avr, uint64_t, void* p) {
  McuBoard* self = static_cast<McuBoard*>(p);
  self->eeprom_busy_ = false;
  avr->data[kMcu.eecr] = static_cast<uint8_t>(avr->data[kMcu.eecr] & ~(1u << kMcu.eepe_bit));
  return 0;
}

void McuBoard::save_eeprom() {
  if (!eeprom_ || opt_.eeprom_path.empty()) return;
  const std::string tmp = opt_.eeprom_path + ".tmp";
  FILE* f = fopen(tmp.c_str(), "wb");
  if (!f) return;
  const bool ok = fwrite(eeprom_, 1, eeprom_size_, f) == eeprom_size_;
  if (fclose(f) == 0 && ok) {
    // Renamed into place: a harness killed mid-save leaves the old image, not half of one.
    rename(tmp.c_str(), opt_.eeprom_path.c_str());
    eeprom_dirty_ = false;
  }
}

// ---------------------------------------------------------------- resets and RAM

void McuBoard::paint_stack() {
  if (!heap_start_) return;
  for (uint32_t a = heap_start_; a <= kMcu.ramend; ++a) avr_->data[a] = kPaint;
}

uint16_t McuBoard::scan_stack() {
  if (!heap_start_) return 0;
  uint32_t a = heap_start_;
  while (a <= kMcu.ramend && avr_->data[a] == kPaint) ++a;
  if (a <= kMcu.ramend) lowest_sp_ = std::min<uint16_t>(lowest_sp_, static_cast<uint16_t>(a));
  return lowest_sp_;
}

void McuBoard::reset(int cause) {
  pending_cause_ = static_cast<uint8_t>(cause);
  avr_reset(avr_);
  pending_cause_ = 0;
}

void McuBoard::on_avr_reset(avr_t* avr) {
  McuBoard* self = nullptr;
  for (int i = 0; i < 4; ++i) {
    if (g_cores[i] == avr) self = g_boards[i];
  }
  if (!self) return;
  if (self->core_reset_) self->core_reset_(avr);
  self->after_reset();
}

void McuBoard::after_reset() {
  // No cause given: the reset came from inside the chip, which here means its watchdog.
  const uint8_t cause = pending_cause_ ? pending_cause_ : 4;
  if (cause < 6) ++resets_[cause];
  scan_stack();
  if (cause == 1) {
    // Power-on: RAM does not survive, so .noinit holds no tag for the firmware to find.
    for (uint32_t a = 0x200; a <= kMcu.ramend; ++a) avr_->data[a] = 0;
  }
  paint_stack();
  uint8_t mcusr = 0;
  if (cause == 1) mcusr = static_cast<uint8_t>(1u << kMcu.porf_bit);
  else if (cause == 2) mcusr = static_cast<uint8_t>(1u << kMcu.extrf_bit);
  else if (cause == 4) mcusr = static_cast<uint8_t>(1u << kMcu.wdrf_bit);
  avr_->data[kMcu.mcusr] = mcusr;
  configure_core();
  markers_.on_mcu_reset();
  // The line to the host: a reset chip has an empty UART; what the host sends next is new.
  xoff_ = false;
  pending_cmds_.clear();
  host_frames_ = FrameTracker();
  board_frames_ = FrameTracker();
  // simavr dropped its cycle timers: the EEPROM write in flight completes (the chip finishes a
  // started write through a reset), and encoder edges not yet shown go out with the next slice.
  if (eeprom_busy_) {
    eeprom_busy_ = false;
    avr_->data[kMcu.eecr] = static_cast<uint8_t>(avr_->data[kMcu.eecr] & ~(1u << kMcu.eepe_bit));
  }
  for (int ch = 0; ch < 4; ++ch) drive_[ch].valid = false;
  force_driven_pins();
}

// ---------------------------------------------------------------- statistics

void McuBoard::reset_stats() {
  markers_.reset(avr_->cycle);
  rtt_.clear();
  stats_since_cycle_ = avr_->cycle;
  rx_bytes_ = tx_bytes_ = xoff_events_ = 0;
  eeprom_writes_ = 0;
  std::fill(cell_writes_.begin(), cell_writes_.end(), 0u);
}

void McuBoard::write_stats_json(FILE* f) {
  const uint64_t now = avr_->cycle;
  scan_stack();
  fprintf(f, "{\"cycles\": %llu, \"sim_s\": %.6f, \"stats_since_s\": %.6f, \"markers\": {",
          (unsigned long long)now, now / double(kFcpu), stats_since_cycle_ / double(kFcpu));
  markers_.write_json(f, now, double(kFcpu));
  fprintf(f, "}, \"ram\": {\"ramend\": %u, \"heap_start\": %u, \"lowest_stack\": %u, \"free_at_lowest\": %d, \"sp_now\": %u}",
          kMcu.ramend, heap_start_, lowest_sp_ == 0xFFFF ? 0 : lowest_sp_,
          (lowest_sp_ == 0xFFFF || !heap_start_) ? -1 : int(lowest_sp_) - int(heap_start_),
          unsigned(avr_->data[kSpl] | (avr_->data[kSpl + 1] << 8)));
  uint32_t max_cell = 0, cells = 0;
  for (uint32_t c : cell_writes_) {
    max_cell = std::max(max_cell, c);
    if (c) ++cells;
  }
  fprintf(f, ", \"eeprom\": {\"writes\": %u, \"cells_written\": %u, \"max_cell_writes\": %u, \"write_us\": %u, "
             "\"writes_by_256_bytes\": [",
          eeprom_writes_, cells, max_cell, opt_.eeprom_write_us);
  // Per 256-byte block, so that a reader who knows the firmware's EEPROM map can tell its
  // regions apart without the harness knowing that map.
  for (size_t blk = 0; blk * 256 < cell_writes_.size(); ++blk) {
    uint64_t n = 0;
    for (size_t a = blk * 256; a < (blk + 1) * 256 && a < cell_writes_.size(); ++a) n += cell_writes_[a];
    fprintf(f, "%s%llu", blk ? ", " : "", (unsigned long long)n);
  }
  fprintf(f, "]}");
  fprintf(f, ", \"uart\": {\"rx_bytes\": %llu, \"tx_bytes\": %llu, \"xoff_events\": %llu, \"queued\": %zu, \"dropped_no_client\": %llu}",
          (unsigned long long)rx_bytes_, (unsigned long long)tx_bytes_, (unsigned long long)xoff_events_,
          from_host_.size(), (unsigned long long)bridge_.bytes_dropped());
  fprintf(f, ", \"rtt_cycles\": {\"n\": %llu, \"median\": %llu, \"p99\": %llu, \"max\": %llu}",
          (unsigned long long)rtt_.n(), (unsigned long long)rtt_.percentile(0.5), (unsigned long long)rtt_.percentile(0.99),
          (unsigned long long)rtt_.max());
  fprintf(f, ", \"resets\": {\"power_on\": %u, \"external\": %u, \"watchdog\": %u}", resets_[1], resets_[2], resets_[4]);
  // What the harness had to add to simavr for this image (docs/simavr.md).
  fprintf(f, ", \"fixes\": {\"pcint_wired\": %s, \"adc_high_channels_via\": %d, \"strict_level_int\": %s}",
          pcint_wired_ ? "true" : "false", adc_spare_, opt_.strict_level_int ? "true" : "false");
  fprintf(f, ", \"state\": %d}", avr_->state);
}

}  // namespace simavr
}  // namespace synhand
