// cobs.cpp — COBS encode/decode (byte-for-byte the algorithm of Cheshire & Baker, 1999).
#include "core/link/cobs.h"

namespace synhand {

uint16_t cobs_encode(const uint8_t* in, uint16_t n, uint8_t* out) {
  CobsWriter w(out);
  for (const uint8_t* const end = in + n; in != end;) w.put(*in++);
  return w.finish();
}

int16_t cobs_decode(const uint8_t* in, uint16_t n, uint8_t* out) {
  uint16_t i = 0, o = 0;
  while (i < n) {
    uint8_t code = in[i++];
    if (code == 0) return -1;                 // a delimiter inside a frame
    if (static_cast<uint16_t>(i + code - 1) > n) return -1;  // the code runs past the end
    for (uint8_t k = 1; k < code; ++k) {
      uint8_t b = in[i++];
      if (b == 0) return -1;
      out[o++] = b;
    }
    if (code != 0xFF && i < n) out[o++] = 0;
  }
  return static_cast<int16_t>(o);
}

}  // namespace synhand
