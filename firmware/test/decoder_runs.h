// decoder_runs.h — a FrameDecoder fed the way the board's link feeds it: runs of bytes up to a
// delimiter written in place (FrameDecoder::room/took, what Hal::serial_read_frame hands over),
// byte by byte (push) where it has no room. For the tests and the decoder's fuzzer.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "core/link/frame.h"

namespace synhand {
namespace test {

// Takes the run that starts at p[*i] into d: at most cap bytes, through its delimiter if one
// comes first; advances *i past it and returns d's result for the run's last byte.
inline FrameDecoder::Result take_run(FrameDecoder& d, const uint8_t* p, size_t n, size_t* i, uint8_t cap) {
  uint8_t fit;
  uint8_t* dst = d.room(&fit);
  if (!fit) return d.push(p[(*i)++]);
  const uint8_t max = fit < cap ? fit : cap;
  uint8_t k = 0;
  while (k < max && *i < n) {
    dst[k++] = p[*i];
    if (p[(*i)++] == 0) break;
  }
  return d.took(k);
}

}  // namespace test
}  // namespace synhand
