// fuzz_frame_decoder.cpp — libFuzzer target: the firmware's frame decoder on arbitrary bytes.
// Whatever it accepts is a frame its own encoder makes: re-encoded and decoded again by a fresh
// decoder, it is the same id, seq and payload; it never claims more than the largest payload.
// A second decoder takes the same bytes in runs up to a delimiter (room/took, as the board's
// link reads them), the run length from the first byte: every result is the same.
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/generated/protocol.h"
#include "core/link/frame.h"
#include "decoder_runs.h"

using synhand::FrameDecoder;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FrameDecoder d, runs;
  const uint8_t cap = size ? static_cast<uint8_t>(data[0] | 1) : 1;
  size_t run_end = 0;  // runs has taken data[0, run_end)
  FrameDecoder::Result run_result = FrameDecoder::kNone;
  for (size_t i = 0; i < size; ++i) {
    const FrameDecoder::Result r = d.push(data[i]);
    if (i == run_end) run_result = synhand::test::take_run(runs, data, size, &run_end, cap);  // a run begins at i
    // Inside a run every byte is non-zero (kNone byte by byte); at its last, the same result.
    const FrameDecoder::Result want = i + 1 == run_end ? run_result : FrameDecoder::kNone;
    if (r != want) abort();
    if (i + 1 == run_end && r == FrameDecoder::kFrame &&
        (runs.id() != d.id() || runs.seq() != d.seq() || runs.payload_len() != d.payload_len() ||
         memcmp(runs.payload(), d.payload(), d.payload_len()) != 0))
      abort();
    if (r != FrameDecoder::kFrame) continue;
    if (d.payload_len() > synhand::proto::kMaxPayload) abort();
    uint8_t wire[synhand::proto::kMaxWireFrame];
    const uint8_t n = synhand::frame_encode(wire, d.id(), d.seq(), d.payload(), d.payload_len());
    if (n < 2 || wire[n - 1] != 0) abort();
    for (uint8_t k = 0; k + 1 < n; ++k)
      if (wire[k] == 0) abort();  // COBS: the delimiter only at the end
    FrameDecoder e;
    FrameDecoder::Result last = FrameDecoder::kNone;
    for (uint8_t k = 0; k < n; ++k) last = e.push(wire[k]);
    if (last != FrameDecoder::kFrame || e.id() != d.id() || e.seq() != d.seq() || e.payload_len() != d.payload_len() ||
        memcmp(e.payload(), d.payload(), d.payload_len()) != 0)
      abort();
  }
  return 0;
}
