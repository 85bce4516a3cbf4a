#include "schemes/payload.h"

#include <sodium.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/error.h"

namespace hwm {

Bits bits_from_hex(const std::string& hex) {
  Bits b;
  std::string h = hex;
  if (h.size() > 2 && h[0] == '0' && (h[1] == 'x' || h[1] == 'X')) h = h.substr(2);
  if (h.empty()) throw ParameterError("empty hexadecimal payload");
  for (char c : h) {
    int v;
    if (c >= '0' && c <= '9') v = c - '0';
    else if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
    else throw ParameterError("'" + hex + "' is not hexadecimal (bad character '" + std::string(1, c) + "')");
    for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>((v >> i) & 1));
  }
  return b;
}

std::string bits_to_hex(const Bits& bits) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < bits.size(); i += 4) {
    int v = 0;
    for (size_t k = 0; k < 4; ++k) v = (v << 1) | (i + k < bits.size() ? bits[i + k] : 0);
    s += digits[v];
  }
  return s;
}

Bits bits_from_bytes(const std::vector<std::uint8_t>& bytes) {
  Bits b;
  b.reserve(bytes.size() * 8);
  for (std::uint8_t c : bytes)
    for (int i = 7; i >= 0; --i) b.push_back(static_cast<std::uint8_t>((c >> i) & 1));
  return b;
}

std::vector<std::uint8_t> bytes_from_bits(const Bits& bits) {
  std::vector<std::uint8_t> out(bits.size() / 8);
  for (size_t i = 0; i < out.size(); ++i) {
    int v = 0;
    for (int k = 0; k < 8; ++k) v = (v << 1) | bits[8 * i + k];
    out[i] = static_cast<std::uint8_t>(v);
  }
  return out;
}

Bits bits_from_text(const std::string& text) {
  return bits_from_bytes(std::vector<std::uint8_t>(text.begin(), text.end()));
}

int robust_frame_bits(int payload_bits) {
  if (payload_bits < 4 || payload_bits % 4 != 0 || payload_bits > 4 * 127)
    throw ParameterError("a robust payload must be 1 to 127 hex digits (4 to 508 bits; text up to 63 bytes), not " +
                         std::to_string(payload_bits) + " bits");
  for (int f : kRobustFrameBits)
    if (f >= kRobustHeaderBits + payload_bits) return f;
  return kRobustFrameBits[std::size(kRobustFrameBits) - 1];
}

Bits frame_robust(const Bits& payload, RobustKind kind) {
  const int size = robust_frame_bits(static_cast<int>(payload.size()));
  const int digits = static_cast<int>(payload.size()) / 4;
  Bits frame;
  frame.reserve(size);
  frame.push_back(kind == RobustKind::kText ? 1 : 0);
  for (int i = 6; i >= 0; --i) frame.push_back(static_cast<std::uint8_t>((digits >> i) & 1));
  frame.insert(frame.end(), payload.begin(), payload.end());
  frame.resize(size, 0);
  return frame;
}

RobustUnframed unframe_robust(const Bits& frame) {
  RobustUnframed u;
  if (frame.size() < static_cast<size_t>(kRobustHeaderBits)) {
    u.problem = "the frame is shorter than its header";
    return u;
  }
  u.kind = frame[0] ? RobustKind::kText : RobustKind::kHex;
  int digits = 0;
  for (int i = 1; i < kRobustHeaderBits; ++i) digits = (digits << 1) | frame[i];
  if (digits == 0 || robust_frame_bits(4 * digits) != static_cast<int>(frame.size())) {
    u.problem = "the header's length (" + std::to_string(digits) + " hex digits) does not make a frame of " +
                std::to_string(frame.size()) + " bits";
    return u;
  }
  if (u.kind == RobustKind::kText && digits % 2 != 0) {
    u.problem = "a text payload of an odd number of hex digits";
    return u;
  }
  const auto end = frame.begin() + kRobustHeaderBits + 4 * digits;
  if (std::any_of(end, frame.end(), [](std::uint8_t b) { return b != 0; })) {
    u.problem = "the frame's padding is not zero";
    return u;
  }
  u.payload.assign(frame.begin() + kRobustHeaderBits, end);
  u.valid = true;
  return u;
}

double bit_error_rate(const Bits& a, const Bits& b) {
  if (a.size() != b.size() || a.empty()) return 1.0;
  int errors = 0;
  for (size_t i = 0; i < a.size(); ++i) errors += a[i] != b[i];
  return static_cast<double>(errors) / static_cast<double>(a.size());
}

double normalized_correlation(const Bits& a, const Bits& b) {
  if (a.size() != b.size() || a.empty()) return 0.0;
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i] ? 1.0 : -1.0;
    mb += b[i] ? 1.0 : -1.0;
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double x = (a[i] ? 1.0 : -1.0) - ma, y = (b[i] ? 1.0 : -1.0) - mb;
    sab += x * y;
    saa += x * x;
    sbb += y * y;
  }
  if (saa <= 0 || sbb <= 0) return 1.0 - 2.0 * bit_error_rate(a, b);
  return sab / std::sqrt(saa * sbb);
}

std::uint32_t keyed_checksum(const std::vector<std::uint8_t>& data, const Key32& key) {
  unsigned char out[4];
  crypto_generichash(out, sizeof out, data.data(), data.size(), key.data(), key.size());
  return (static_cast<std::uint32_t>(out[0]) << 24) | (out[1] << 16) | (out[2] << 8) | out[3];
}

std::uint64_t keyed_checksum64(const std::vector<std::uint8_t>& data, const Key32& key) {
  unsigned char out[8];
  crypto_generichash(out, sizeof out, data.data(), data.size(), key.data(), key.size());
  std::uint64_t c = 0;
  for (unsigned char b : out) c = (c << 8) | b;
  return c;
}

namespace {
void push_u32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int i = 3; i >= 0; --i) v.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}
}  // namespace

Bits frame_payload(const std::vector<std::uint8_t>& bytes, const Key32& key) {
  std::vector<std::uint8_t> framed;
  push_u32(framed, static_cast<std::uint32_t>(bytes.size()));
  framed.insert(framed.end(), bytes.begin(), bytes.end());
  push_u32(framed, keyed_checksum(framed, key));
  return bits_from_bytes(framed);
}

Unframed unframe_payload(const Bits& bits, const Key32& key) {
  Unframed u;
  if (bits.size() < kFrameOverheadBits) {
    u.problem = "fewer bits than a frame header";
    return u;
  }
  const std::vector<std::uint8_t> all = bytes_from_bits(bits);
  const std::uint32_t n = (static_cast<std::uint32_t>(all[0]) << 24) | (all[1] << 16) | (all[2] << 8) | all[3];
  if (static_cast<std::uint64_t>(n) + 8 > all.size()) {
    u.problem = "the length field (" + std::to_string(n) + " bytes) exceeds what was extracted";
    return u;
  }
  std::vector<std::uint8_t> framed(all.begin(), all.begin() + 4 + n);
  const std::uint32_t stored = (static_cast<std::uint32_t>(all[4 + n]) << 24) | (all[5 + n] << 16) |
                               (all[6 + n] << 8) | all[7 + n];
  if (keyed_checksum(framed, key) != stored) {
    u.problem = "checksum mismatch";
    return u;
  }
  u.intact = true;
  u.bytes.assign(framed.begin() + 4, framed.end());
  return u;
}

}  // namespace hwm
