#include "schemes/payload.h"

#include <sodium.h>

#include <cmath>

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
