// Error correction of the robust payload (beyond the paper, Section VIII's "more advanced error-correction
// coding"): payload + 40-bit keyed check (BLAKE2b of the payload bytes with an 8-byte output, key K_rob, top
// 40 bits), then the K = 7, rate 1/2 convolutional code (polynomials 0x6d, 0x4f, six zero tail bits) decoded
// by Karn's soft-decision Viterbi decoder (libfec, portable C path, so every machine decodes the same). Where
// one copy of the rate 1/2 code does not fit, the code is punctured to rate 2/3 (of every four coded bits
// the fourth is not sent; the decoder reads it as "no information"). The check's length makes a wrong key,
// or an unmarked mesh, pass with probability 2^-40 per decoded hypothesis (docs/robust_sync.md).
#pragma once

#include <vector>

#include "keys/keys.h"
#include "schemes/payload.h"

namespace hwm {

constexpr int kRobustCheckBits = 40;
// Coded bits of a payload of `payload_bits`: 2 (R + 40 + 6), or 3/4 of that, rounded up, when punctured.
int robust_coded_bits(int payload_bits, bool punctured = false);

// The payload followed by its 40-bit keyed check (the "check" mode: repetition and soft decoding only).
Bits append_robust_check(const Bits& payload, const Key32& key);

// The coded bits of a payload (the rate 1/2 code, or its rate 2/3 puncturing).
Bits encode_robust(const Bits& payload, const Key32& key, bool punctured = false);

// The soft values of a punctured code put back at the rate 1/2 positions (0, no information, where a bit
// was not sent); an unpunctured input is returned as it is.
std::vector<double> depuncture_robust(const std::vector<double>& soft, int payload_bits, bool punctured);

// The K = 7, rate 1/2 code itself (also the coded high-capacity mark's inner code, hc_coded.h): 2 (n + 6)
// coded bits for n message bits, six zero tail bits.
Bits convolve_k7(const Bits& message);
// Karn's soft-decision Viterbi decoder (libfec's portable path) of `nbits` message bits from 2 (nbits + 6)
// soft values (positive for 1, magnitude a confidence, any scale).
Bits viterbi_k7(const std::vector<double>& soft, int nbits);

struct RobustDecoded {
  Bits payload;
  bool intact = false;  // the keyed check matches
  double score = 0;     // agreement of the soft input with the re-encoded codeword, in [-1, 1]
};
// `soft` per coded bit: positive for 1, magnitude a confidence (any scale); robust_coded_bits(payload_bits,
// punctured) of them.
RobustDecoded decode_robust(const std::vector<double>& soft, int payload_bits, const Key32& key, bool punctured = false);

}  // namespace hwm
