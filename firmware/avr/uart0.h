// uart0.h — USART0 at 1 Mbaud with interrupt-driven receive and transmit rings (not HardwareSerial).
//
// Arduino's HardwareSerial keeps 64-byte rings and lost frames at 1 Mbaud; this driver keeps a
// 256-byte receive ring filled by a minimal ISR and a 512-byte transmit ring drained by the
// data-register-empty interrupt, the sizes the native simulator models.
#pragma once
#include <stdint.h>

#include "core/generated/protocol.h"

namespace synhand {
namespace avr {

void uart0_begin();
// Next received byte, or -1.
int16_t uart0_read();
// Up to max received bytes into dst, up to and including the first 0x00; returns how many.
uint8_t uart0_read_frame(uint8_t* dst, uint8_t max);
// Copies up to n bytes into the transmit ring; returns how many fitted. Never blocks.
uint16_t uart0_write(const uint8_t* data, uint16_t n);
uint16_t uart0_tx_free();
// Room for n (up to kUart0TxClaimMax, the longest frame) bytes at the transmit ring's head,
// contiguous: the ring has that many spare bytes past its end, and uart0_tx_commit() moves what
// landed there to the ring's start. nullptr when fewer than n + spare are free (spare: what the
// sender wants left for others, the link's reply reserve). A sender writes a frame
// there in place instead of building it elsewhere and copying it in (the copy was ~540 cycles
// for a telemetry frame).
static const uint16_t kUart0TxClaimMax = synhand::proto::kMaxWireFrame;
uint8_t* uart0_tx_claim(uint16_t n, uint16_t spare);
// Queues the first n bytes of the last claim.
void uart0_tx_commit(uint16_t n);
// Bytes lost since the last call (ring full, or a UART overrun when counted; see config.h).
uint16_t uart0_take_dropped();

}  // namespace avr
}  // namespace synhand
