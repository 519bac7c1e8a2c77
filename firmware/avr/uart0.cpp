// uart0.cpp — USART0 rings and ISRs; the receive ISR is kept to a few dozen cycles.
//
// At 1 Mbaud a byte arrives every 160 CPU cycles and the UART buffers two, so every ISR of the
// firmware together must never hold interrupts off for much more than 300 cycles. The counts
// shared with the main loop are only changed by it with interrupts masked; everything the ISRs
// touch alone (head of rx, tail of tx) needs no lock.
#include "avr/uart0.h"

#include <string.h>

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "avr/cycle_markers.h"
#include "avr/defaults.h"

namespace synhand {
namespace avr {

namespace {

static_assert((SYNHAND_UART_RX_SIZE & (SYNHAND_UART_RX_SIZE - 1)) == 0, "rx ring: power of two");
static_assert((SYNHAND_UART_TX_SIZE & (SYNHAND_UART_TX_SIZE - 1)) == 0, "tx ring: power of two");
static_assert(SYNHAND_UART_RX_SIZE == 256, "the rx head is a uint8_t that wraps by itself");
static_assert(SYNHAND_UART_TX_SIZE == 512, "the tx ISR masks the tail's high byte to 0..1");

uint8_t rx_buf[SYNHAND_UART_RX_SIZE];
uint8_t rx_head;                // ISR only
uint8_t rx_tail;                // main loop only
volatile uint16_t rx_count;     // 0..256: a full ring must stay distinguishable from empty
volatile uint16_t rx_dropped;

// The ring, then kUart0TxClaimMax bytes past its end for a claim that runs over it (the ISR
// never reads them: its tail wraps at SYNHAND_UART_TX_SIZE).
uint8_t tx_buf[SYNHAND_UART_TX_SIZE + kUart0TxClaimMax];
uint16_t tx_head;               // main loop only
uint16_t tx_tail;               // ISR only
volatile uint16_t tx_count;

}  // namespace

void uart0_begin() {
  UCSR0B = 0;
  rx_head = rx_tail = 0;
  rx_count = rx_dropped = 0;
  tx_head = tx_tail = tx_count = 0;
  UCSR0A = _BV(U2X0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);  // 8N1
  // Written last: simavr derives its byte time when UBRR is written, from the U2X and frame
  // bits set at that moment (written first it would simulate 500 kbaud). The chip does not care.
  UBRR0 = SYNHAND_UBRR0;
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

int16_t uart0_read() {
  uint8_t c;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (rx_count == 0) return -1;
    // Read the byte before the count frees its slot.
    c = rx_buf[rx_tail];
    --rx_count;
  }
  ++rx_tail;
  return c;
}

uint8_t uart0_read_frame(uint8_t* dst, uint8_t max) {
  // The count once, the copy with interrupts on (the ISR only appends behind what is counted),
  // the count once more: two short critical sections for a frame where uart0_read has one a byte.
  uint16_t avail;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { avail = rx_count; }
  const uint8_t m = avail < max ? static_cast<uint8_t>(avail) : max;
  uint8_t t = rx_tail;  // wraps at 256 by itself
  uint8_t n = 0;
  while (n < m) {
    const uint8_t c = rx_buf[t++];
    dst[n++] = c;
    if (c == 0) break;
  }
  rx_tail = t;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { rx_count = static_cast<uint16_t>(rx_count - n); }
  return n;
}

uint16_t uart0_tx_free() {
  uint16_t used;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { used = tx_count; }
  return static_cast<uint16_t>(SYNHAND_UART_TX_SIZE - used);
}

uint16_t uart0_write(const uint8_t* data, uint16_t n) {
  const uint16_t room = uart0_tx_free();
  if (n > room) n = room;
  if (n == 0) return 0;
  // The slots beyond tx_count are the main loop's until the count says otherwise. Copied in
  // at most two runs (up to the end of the ring, then from its start): memcpy moves a byte in
  // 7 cycles where an indexed, masked loop takes 17.
  const uint16_t h = tx_head;
  const uint16_t first = static_cast<uint16_t>(SYNHAND_UART_TX_SIZE - h) < n ? static_cast<uint16_t>(SYNHAND_UART_TX_SIZE - h) : n;
  memcpy(tx_buf + h, data, first);
  if (first < n) memcpy(tx_buf, data + first, n - first);
  tx_head = static_cast<uint16_t>((h + n) & (SYNHAND_UART_TX_SIZE - 1));
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    tx_count += n;
    UCSR0B |= _BV(UDRIE0);
  }
  return n;
}

uint8_t* uart0_tx_claim(uint16_t n, uint16_t spare) {
  if (n > kUart0TxClaimMax || n + spare > uart0_tx_free()) return nullptr;
  return tx_buf + tx_head;
}

void uart0_tx_commit(uint16_t n) {
  if (n == 0) return;
  const uint16_t h = tx_head;
  const uint16_t end = static_cast<uint16_t>(h + n);
  // Bytes written past the ring's end belong at its start (free slots: the claim checked).
  if (end > SYNHAND_UART_TX_SIZE) memcpy(tx_buf, tx_buf + SYNHAND_UART_TX_SIZE, end - SYNHAND_UART_TX_SIZE);
  tx_head = static_cast<uint16_t>(end & (SYNHAND_UART_TX_SIZE - 1));
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    tx_count += n;
    UCSR0B |= _BV(UDRIE0);
  }
}

uint16_t uart0_take_dropped() {
  uint16_t d;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    d = rx_dropped;
    rx_dropped = 0;
  }
  return d;
}

}  // namespace avr
}  // namespace synhand

using namespace synhand::avr;

// The two ISRs are written in assembly: per byte they are the firmware's most frequent
// interrupts (up to 100 k/s each way), and GCC 5's ISR prologue saves r0, r1 and RAMPZ and
// more registers than the work needs. In C they took 92 (receive) and 85 (transmit) cycles;
// here 66 and 64 (docs/avr.md has the counts). The equivalent C is in the comments.

// The registers both ISRs use, saved and restored around them (SREG through r24).
#define UART_ISR_SAVE \
  "push r24\n\t" "in   r24, __SREG__\n\t" "push r24\n\t" "push r25\n\t" "push r30\n\t" "push r31\n\t"
#define UART_ISR_RETURN \
  "pop  r31\n\t" "pop  r30\n\t" "pop  r25\n\t" "pop  r24\n\t" "out  __SREG__, r24\n\t" "pop  r24\n\t" "reti\n\t"
#if SYNHAND_CYCLE_MARKERS
#define UART_MARK(reg, code) "ldi " reg ", %[" code "]\n\t" "out %[gpior0], " reg "\n\t"
#else
#define UART_MARK(reg, code)
#endif
#if SYNHAND_COUNT_UART_OVERRUN
#define UART_READ_STATUS "lds r25, %[ucsra]\n\t"
#define UART_CHECK_DOR   "sbrc r25, %[dor]\n\t" "rjmp 5f\n\t"
#else
#define UART_READ_STATUS
#define UART_CHECK_DOR
#endif

// if (UCSR0A & DOR0) ++rx_dropped;   c = UDR0;
// if (rx_count == 256) ++rx_dropped;
// else { rx_buf[rx_head++] = c; ++rx_count; }
ISR(USART0_RX_vect, ISR_NAKED) {
  __asm__ __volatile__(
      UART_ISR_SAVE
      UART_MARK("r24", "rx_begin")
      UART_READ_STATUS                    // UCSR0A describes the byte in UDR0: read it first
      "lds  r24, %[udr]\n\t"
      UART_CHECK_DOR
      "1:\n\t"
      "lds  r31, %[count]+1\n\t"          // the count is 0..256: only 256 has a high byte
      "cpi  r31, 1\n\t"
      "breq 6f\n\t"
      "lds  r25, %[head]\n\t"
      "mov  r30, r25\n\t"
      "ldi  r31, 0\n\t"
      "subi r30, lo8(-(%[buf]))\n\t"
      "sbci r31, hi8(-(%[buf]))\n\t"
      "st   Z, r24\n\t"
      "inc  r25\n\t"                      // the uint8_t head wraps at 256 by itself
      "sts  %[head], r25\n\t"
      "lds  r30, %[count]\n\t"
      "lds  r31, %[count]+1\n\t"
      "adiw r30, 1\n\t"
      "sts  %[count]+1, r31\n\t"
      "sts  %[count], r30\n\t"
      "2:\n\t"
      UART_MARK("r25", "rx_end")
      UART_ISR_RETURN
      "5:\n\t"                            // rare: the UART itself lost a byte
      "lds  r30, %[dropped]\n\t"
      "lds  r31, %[dropped]+1\n\t"
      "adiw r30, 1\n\t"
      "sts  %[dropped]+1, r31\n\t"
      "sts  %[dropped], r30\n\t"
      "rjmp 1b\n\t"
      "6:\n\t"                            // rare: the ring is full, the byte is lost
      "lds  r30, %[dropped]\n\t"
      "lds  r31, %[dropped]+1\n\t"
      "adiw r30, 1\n\t"
      "sts  %[dropped]+1, r31\n\t"
      "sts  %[dropped], r30\n\t"
      "rjmp 2b\n\t"
      :
      : [udr] "n"(_SFR_MEM_ADDR(UDR0)), [ucsra] "n"(_SFR_MEM_ADDR(UCSR0A)), [dor] "n"(DOR0),
        [gpior0] "n"(_SFR_IO_ADDR(GPIOR0)), [rx_begin] "n"(MARK_UART_RX_BEGIN),
        [rx_end] "n"(MARK_UART_RX_END), [buf] "i"(rx_buf), [head] "i"(&rx_head),
        [count] "i"(&rx_count), [dropped] "i"(&rx_dropped));
}

// UDR0 = tx_buf[tx_tail];  tx_tail = (tx_tail + 1) & 511;
// if (--tx_count == 0) UCSR0B &= ~UDRIE0;
ISR(USART0_UDRE_vect, ISR_NAKED) {
  __asm__ __volatile__(
      UART_ISR_SAVE
      UART_MARK("r24", "tx_begin")
      "lds  r24, %[tail]\n\t"
      "lds  r25, %[tail]+1\n\t"
      "movw r30, r24\n\t"
      "subi r30, lo8(-(%[buf]))\n\t"
      "sbci r31, hi8(-(%[buf]))\n\t"
      "ld   r30, Z\n\t"
      "sts  %[udr], r30\n\t"
      "adiw r24, 1\n\t"
      "andi r25, %[tail_mask_hi]\n\t"
      "sts  %[tail]+1, r25\n\t"
      "sts  %[tail], r24\n\t"
      "lds  r24, %[count]\n\t"
      "lds  r25, %[count]+1\n\t"
      "sbiw r24, 1\n\t"
      "sts  %[count]+1, r25\n\t"
      "sts  %[count], r24\n\t"
      "breq 5f\n\t"                       // flags still from sbiw: the ring is now empty
      "2:\n\t"
      UART_MARK("r25", "tx_end")
      UART_ISR_RETURN
      "5:\n\t"
      "lds  r24, %[ucsrb]\n\t"
      "andi r24, %[no_udrie]\n\t"
      "sts  %[ucsrb], r24\n\t"
      "rjmp 2b\n\t"
      :
      : [udr] "n"(_SFR_MEM_ADDR(UDR0)), [ucsrb] "n"(_SFR_MEM_ADDR(UCSR0B)),
        [no_udrie] "n"(static_cast<uint8_t>(~_BV(UDRIE0))),
        [tail_mask_hi] "n"((SYNHAND_UART_TX_SIZE - 1) >> 8),
        [gpior0] "n"(_SFR_IO_ADDR(GPIOR0)), [tx_begin] "n"(MARK_UART_TX_BEGIN),
        [tx_end] "n"(MARK_UART_TX_END), [buf] "i"(tx_buf), [tail] "i"(&tx_tail),
        [count] "i"(&tx_count));
}
