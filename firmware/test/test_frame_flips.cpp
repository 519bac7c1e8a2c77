// test_frame_flips.cpp — every 1-, 2- and 3-bit error of every golden frame is refused.
//
// For each valid golden frame W of L bytes (delimiter included, N = 8L bits), every pattern of
// one, two or three flipped bits is checked, none sampled: the count of patterns checked must be
// C(N,1) + C(N,2) + C(N,3) exactly. The corrupted W', then a clean frame T (another golden
// frame), go byte by byte into a fresh FrameDecoder; no frame but T may come out. T is there
// because a flip of W's delimiter merges W' with whatever follows it.
//
// All 1- and 2-bit patterns are decoded literally. Of the 3-bit patterns (up to 133 million for
// the largest frame: too many to decode one by one in CI time), these are decoded literally:
//   - those touching the delimiter byte (frames merge), or making some byte 0x00 (frames split),
//   - those touching a marker bit (bit 7 of a check byte) or a spare bit (bits 4..6 of the last),
//   - those whose CRC syndrome (below) is 0, i.e. that the CRC alone would let through,
//   - and, as a cross-check of the syndromes, all whose three bits lie within 16 bits.
// Every other 3-bit pattern leaves the frame's boundaries and its check bytes' structure as
// they were: the decoder sees one frame of the same length and accepts it only if the CRC-32 of
// the received encoded bytes equals the received check value. The CRC is linear over a fixed
// length: crc(x ^ e) = crc(x) ^ crc(x) ^ crc(x ^ e), where the last two depend only on e, and e
// is a sum of single bits. So each bit b gets a syndrome s(b): for an encoded byte, what
// flipping it alone does to crc32 of the encoded bytes; for a check data bit (7i + k of the
// value), 1 << (7i + k). A pattern gets through iff the XOR of its bits' syndromes is 0, which
// the test evaluates for each of those patterns (those with syndrome 0 go to the literal path).
#include "doctest_include.h"
#include <string.h>

#include <chrono>
#include <vector>

#include "core/crc32.h"
#include "core/link/frame.h"
#include "generated_vectors.h"

using namespace synhand;

namespace {

struct Flips {
  const uint8_t* w;  // the frame, delimiter included
  uint16_t L;
  const golden::Vector* t;  // the clean frame behind it
  std::vector<uint32_t> syn;
  std::vector<uint8_t> structural;  // delimiter, marker and spare bits
  uint64_t checked[4] = {0, 0, 0, 0};
  uint64_t literal = 0, by_syndrome = 0, accepted = 0;

  Flips(const uint8_t* frame, uint16_t len, const golden::Vector* next) : w(frame), L(len), t(next) {
    const uint16_t n = static_cast<uint16_t>(8 * L);
    const uint16_t body = static_cast<uint16_t>(L - 1 - proto::kCheckLen);
    syn.assign(n, 0);
    structural.assign(n, 0);
    const uint32_t crc0 = crc32(w, body);
    std::vector<uint8_t> e(w, w + body);
    for (uint16_t b = 0; b < n; ++b) {
      const uint16_t byte = b / 8;
      const uint8_t bit = b % 8;
      if (byte == L - 1) {
        structural[b] = 1;
      } else if (byte >= body) {
        const uint8_t i = static_cast<uint8_t>(byte - body);
        const bool last = i == proto::kCheckLen - 1;
        if (bit == 7 || (last && bit >= proto::kCheckBits - 7 * (proto::kCheckLen - 1))) structural[b] = 1;
        else syn[b] = 1u << (7 * i + bit);
      } else {
        e[byte] ^= static_cast<uint8_t>(1u << bit);
        syn[b] = crc32(e.data(), body) ^ crc0;
        e[byte] ^= static_cast<uint8_t>(1u << bit);
      }
    }
  }

  // Whether flipping bits p[0..n) turns some byte of the frame into 0x00.
  bool makes_zero(const uint16_t* p, int n) const {
    for (int a = 0; a < n; ++a) {
      const uint16_t byte = p[a] / 8;
      uint8_t m = 0;
      for (int c = 0; c < n; ++c)
        if (p[c] / 8 == byte) m ^= static_cast<uint8_t>(1u << (p[c] % 8));
      if (w[byte] == m) return true;
    }
    return false;
  }

  // W' then T through a fresh decoder: how many frames came out that are not T.
  int decode(const uint16_t* p, int n) {
    ++literal;
    uint8_t buf[proto::kMaxWireFrame];
    memcpy(buf, w, L);
    for (int a = 0; a < n; ++a) buf[p[a] / 8] ^= static_cast<uint8_t>(1u << (p[a] % 8));
    FrameDecoder d;
    int bad = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const uint8_t* s = pass ? t->frame : buf;
      const uint16_t len = pass ? t->frame_len : L;
      for (uint16_t k = 0; k < len; ++k) {
        if (d.push(s[k]) != FrameDecoder::kFrame) continue;
        const bool is_t = d.id() == t->id && d.seq() == t->seq && d.payload_len() == t->payload_len &&
                          memcmp(d.payload(), t->payload, t->payload_len) == 0;
        if (!is_t) ++bad;
      }
    }
    return bad;
  }

  void run() {
    const uint16_t n = static_cast<uint16_t>(8 * L);
    uint16_t p[3];
    for (p[0] = 0; p[0] < n; ++p[0]) {
      ++checked[1];
      accepted += decode(p, 1);
      for (p[1] = static_cast<uint16_t>(p[0] + 1); p[1] < n; ++p[1]) {
        ++checked[2];
        accepted += decode(p, 2);
        const bool s01 = structural[p[0]] || structural[p[1]];
        const uint32_t x01 = syn[p[0]] ^ syn[p[1]];
        for (p[2] = static_cast<uint16_t>(p[1] + 1); p[2] < n; ++p[2]) {
          ++checked[3];
          if (s01 || structural[p[2]] || (x01 ^ syn[p[2]]) == 0 || p[2] - p[0] < 16 || makes_zero(p, 3)) {
            accepted += decode(p, 3);
          } else {
            ++by_syndrome;  // one frame, same length, check bytes well formed: refused iff syndrome != 0
          }
        }
      }
    }
  }
};

uint64_t choose(uint64_t n, uint64_t k) {
  uint64_t r = 1;
  for (uint64_t i = 0; i < k; ++i) r = r * (n - i) / (i + 1);
  return r;
}

}  // namespace

TEST_CASE("every 1-, 2- and 3-bit error of every golden frame is refused (exhaustive)") {
  const auto t0 = std::chrono::steady_clock::now();
  const golden::Vector* hello = 0;
  const golden::Vector* other = 0;
  for (unsigned i = 0; i < golden::kVectorCount; ++i) {
    const golden::Vector& v = golden::kVectors[i];
    if (v.valid && !v.after_garbage && !strcmp(v.name, "hello")) hello = &v;
    if (v.valid && !v.after_garbage && !other && strcmp(v.name, "hello")) other = &v;
  }
  REQUIRE(hello);
  REQUIRE(other);
  uint64_t want = 0, got = 0, frames = 0, literal = 0, by_syndrome = 0;
  for (unsigned i = 0; i < golden::kVectorCount; ++i) {
    const golden::Vector& v = golden::kVectors[i];
    if (!v.valid || v.after_garbage) continue;
    CAPTURE(v.name);
    REQUIRE(v.frame_len <= proto::kMaxWireFrame);
    Flips f(v.frame, v.frame_len, &v == hello ? other : hello);
    f.run();
    CHECK(f.accepted == 0);
    const uint64_t n = 8u * v.frame_len;
    CHECK(f.checked[1] == n);
    CHECK(f.checked[2] == choose(n, 2));
    CHECK(f.checked[3] == choose(n, 3));
    CHECK(f.literal + f.by_syndrome == n + choose(n, 2) + choose(n, 3));
    want += n + choose(n, 2) + choose(n, 3);
    got += f.checked[1] + f.checked[2] + f.checked[3];
    literal += f.literal;
    by_syndrome += f.by_syndrome;
    ++frames;
  }
  CHECK(frames == 14);
  CHECK(got == want);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE(frames << " frames, " << got << " patterns: " << literal << " decoded, " << by_syndrome
                 << " by CRC syndrome, " << s << " s");
}
