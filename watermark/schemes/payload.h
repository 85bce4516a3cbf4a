// Payload coding shared by the marks and the command line: bit strings from hex or text, the framed
// byte payload of the high-capacity mark (length, bytes, keyed checksum), and the robustness measures of
// Section VII-B (normalised correlation, bit error rate).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "keys/keys.h"

namespace hwm {

using Bits = std::vector<std::uint8_t>;  // one 0/1 value per element, most significant first

Bits bits_from_hex(const std::string& hex);  // throws ParameterError on a non-hex character
std::string bits_to_hex(const Bits& bits);   // zero-padded to whole hex digits
Bits bits_from_bytes(const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> bytes_from_bits(const Bits& bits);  // whole bytes only
Bits bits_from_text(const std::string& text);

// Normalised correlation of the +-1 sequences, mean-centred (Wang et al.), in [-1, 1]; when either
// sequence is constant the plain agreement (1 - 2 BER) is returned.
double normalized_correlation(const Bits& extracted, const Bits& expected);
double bit_error_rate(const Bits& extracted, const Bits& expected);

// BLAKE2b-32 of `data` keyed by `key`, big-endian (the high-capacity frame and the robust code's check).
std::uint32_t keyed_checksum(const std::vector<std::uint8_t>& data, const Key32& key);
// The same with an 8-byte BLAKE2b output (the robust payload's 40-bit check takes its top bits).
std::uint64_t keyed_checksum64(const std::vector<std::uint8_t>& data, const Key32& key);

// The robust frame, what the robust mark carries outside the paper's scheme: an 8-bit header
// (its top bit 1 for a text payload, 0 for hex; the other 7 the payload's length in hex digits, 1 to 127),
// the payload, then zeros up to the next of kRobustFrameBits. An extractor tries those nine lengths, not 127;
// a payload of 64 bits (16 hex digits, or 8 characters of text) makes a frame of 72.
enum class RobustKind { kHex, kText };
inline constexpr int kRobustFrameBits[] = {24, 40, 72, 104, 136, 200, 264, 392, 520};
constexpr int kRobustHeaderBits = 8;
// The frame length for a payload of `payload_bits`; ParameterError unless it is 4 to 508 bits in whole hex
// digits.
int robust_frame_bits(int payload_bits);
Bits frame_robust(const Bits& payload, RobustKind kind);
struct RobustUnframed {
  bool valid = false;  // the header's length makes this frame's size and the padding is zero
  RobustKind kind = RobustKind::kHex;
  Bits payload;
  std::string problem;
};
RobustUnframed unframe_robust(const Bits& frame);

// [32-bit length][bytes][32-bit keyed BLAKE2b checksum of length and bytes].
Bits frame_payload(const std::vector<std::uint8_t>& bytes, const Key32& key);
constexpr int kFrameOverheadBits = 64;
struct Unframed {
  bool intact = false;
  std::vector<std::uint8_t> bytes;
  std::string problem;  // why it is not intact
};
// `available` bits were extracted (the frame's prefix); reads the length first.
Unframed unframe_payload(const Bits& bits, const Key32& key);

}  // namespace hwm
