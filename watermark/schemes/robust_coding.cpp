#include "schemes/robust_coding.h"

extern "C" {
#include <fec.h>
}

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/error.h"

namespace hwm {

namespace {

constexpr int kPolyA = V27POLYA, kPolyB = V27POLYB, kTail = 6;

int parity(unsigned x) { return __builtin_parity(x); }

}  // namespace

Bits convolve_k7(const Bits& message) {
  Bits out;
  unsigned state = 0;
  for (size_t i = 0; i < message.size() + kTail; ++i) {
    const unsigned bit = i < message.size() ? message[i] : 0;
    state = (state << 1) | bit;
    out.push_back(static_cast<std::uint8_t>(parity(state & kPolyA)));
    out.push_back(static_cast<std::uint8_t>(parity(state & kPolyB)));
  }
  return out;
}

Bits viterbi_k7(const std::vector<double>& soft, int nbits) {
  if (static_cast<int>(soft.size()) != 2 * (nbits + kTail)) throw Error("Viterbi decoder: wrong number of coded bits");
  double scale = 0;
  for (double s : soft) scale = std::max(scale, std::abs(s));
  if (scale <= 0) scale = 1;
  std::vector<unsigned char> sym(soft.size());
  for (size_t i = 0; i < soft.size(); ++i)  // 0 = certain 0, 255 = certain 1, 128 = no information
    sym[i] = static_cast<unsigned char>(std::clamp(std::lround(127.5 + 127.5 * soft[i] / scale), 0L, 255L));
  std::unique_ptr<void, void (*)(void*)> vp(create_viterbi27_port(nbits), delete_viterbi27_port);
  if (!vp) throw Error("Viterbi decoder: libfec could not allocate the decoder");
  init_viterbi27_port(vp.get(), 0);
  update_viterbi27_blk_port(vp.get(), sym.data(), nbits + kTail);
  std::vector<unsigned char> data((nbits + 7) / 8, 0);
  chainback_viterbi27_port(vp.get(), data.data(), static_cast<unsigned>(nbits), 0);
  Bits message(nbits);
  for (int i = 0; i < nbits; ++i) message[i] = (data[i / 8] >> (7 - i % 8)) & 1;
  return message;
}

namespace {

// Rate 2/3 puncturing: of the coded bits A0 B0 A1 B1 of every two message bits, B1 is not sent.
bool sent(size_t i) { return i % 4 != 3; }

Bits puncture(const Bits& full) {
  Bits out;
  for (size_t i = 0; i < full.size(); ++i)
    if (sent(i)) out.push_back(full[i]);
  return out;
}

}  // namespace

Bits append_robust_check(const Bits& payload, const Key32& key) {
  Bits padded = payload;
  while (padded.size() % 8) padded.push_back(0);
  const std::uint64_t c = keyed_checksum64(bytes_from_bits(padded), key);
  Bits m = payload;
  for (int i = 63; i >= 64 - kRobustCheckBits; --i) m.push_back(static_cast<std::uint8_t>((c >> i) & 1));
  return m;
}

int robust_coded_bits(int payload_bits, bool punctured) {
  const int full = 2 * (payload_bits + kRobustCheckBits + kTail);
  return punctured ? (3 * full + 3) / 4 : full;  // full is even: positions 4k + 3 are dropped
}

Bits encode_robust(const Bits& payload, const Key32& key, bool punctured) {
  const Bits full = convolve_k7(append_robust_check(payload, key));
  return punctured ? puncture(full) : full;
}

std::vector<double> depuncture_robust(const std::vector<double>& soft, int payload_bits, bool punctured) {
  if (static_cast<int>(soft.size()) != robust_coded_bits(payload_bits, punctured))
    throw Error("robust decoder: wrong number of coded bits");
  if (!punctured) return soft;
  std::vector<double> full(robust_coded_bits(payload_bits, false), 0.0);
  size_t k = 0;
  for (size_t i = 0; i < full.size(); ++i)
    if (sent(i)) full[i] = soft[k++];
  return full;
}

RobustDecoded decode_robust(const std::vector<double>& received, int payload_bits, const Key32& key, bool punctured) {
  const int nbits = payload_bits + kRobustCheckBits;
  const std::vector<double> soft = depuncture_robust(received, payload_bits, punctured);
  const Bits message = viterbi_k7(soft, nbits);
  RobustDecoded r;
  r.payload.assign(message.begin(), message.begin() + payload_bits);
  r.intact = append_robust_check(r.payload, key) == message;
  const Bits code = convolve_k7(message);
  double agree = 0, total = 0;
  for (size_t i = 0; i < soft.size(); ++i) {
    agree += (code[i] ? 1 : -1) * soft[i];
    total += std::abs(soft[i]);
  }
  r.score = total > 0 ? agree / total : 0;
  return r;
}

}  // namespace hwm
