// Error correction of the robust payload (beyond the paper, Section VIII's "more advanced error-correction
// coding"): payload + 24-bit keyed check (BLAKE2b of the payload bytes, key K_rob, top 24 bits), then the
// K = 7, rate 1/2 convolutional code (polynomials 0x6d, 0x4f, six zero tail bits) decoded by Karn's
// soft-decision Viterbi decoder (libfec, portable C path, so every machine decodes the same).
#pragma once

#include <vector>

#include "keys/keys.h"
#include "schemes/payload.h"

namespace hwm {

constexpr int kRobustCheckBits = 24;
int robust_coded_bits(int payload_bits);  // 2 (R + 24 + 6)

// The payload followed by its 24-bit keyed check (the "check" mode: repetition and soft decoding only).
Bits append_robust_check(const Bits& payload, const Key32& key);

// The coded bits of a payload.
Bits encode_robust(const Bits& payload, const Key32& key);

struct RobustDecoded {
  Bits payload;
  bool intact = false;  // the keyed check matches
  double score = 0;     // agreement of the soft input with the re-encoded codeword, in [-1, 1]
};
// `soft` per coded bit: positive for 1, magnitude a confidence (any scale).
RobustDecoded decode_robust(const std::vector<double>& soft, int payload_bits, const Key32& key);

}  // namespace hwm
