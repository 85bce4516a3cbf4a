// Keys (Sections IV-VI): one secret derives every key the paper names through BLAKE2b (libsodium's
// crypto_generichash and crypto_kdf), and every dither, table and permutation comes from a ChaCha20
// keystream mapped to numbers by our own code, so the same key gives the same marks on any machine.
// The exact byte-level specification is in docs/keys.md.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hwm {

using Key32 = std::array<std::uint8_t, 32>;

enum class KeyId : int { kRob = 1, kHc = 2, kM1 = 3, kTheta = 4, kTTheta = 5, kM2 = 6, kR = 7, kTR = 8 };

class Keys {
 public:
  static Keys from_passphrase(const std::string& passphrase);
  // The whole file's bytes are the secret; throws ParameterError when it cannot be read or is empty.
  static Keys from_file(const std::string& path);
  const Key32& get(KeyId id) const { return sub_[static_cast<int>(id)]; }
  const Key32& master() const { return master_; }

 private:
  static Keys from_bytes(const std::uint8_t* data, std::size_t size);
  Key32 master_{};
  std::array<Key32, 9> sub_{};
};

// ChaCha20 (original 64-bit nonce variant) keystream: nonce = stream id, little-endian; block counter
// from 0. Numbers are read as little-endian 64-bit words.
class KeyedStream {
 public:
  KeyedStream(const Key32& key, std::uint64_t stream_id = 0);
  std::uint64_t next_u64();
  // Uniform in [0, 1): the top 53 bits of a word times 2^-53.
  double next_double() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * next_double(); }
  // Uniform integer in [0, n), n >= 1, by rejection (no modulo bias).
  std::uint64_t below(std::uint64_t n);
  int bit() { return static_cast<int>(next_u64() >> 63); }

 private:
  void refill();
  Key32 key_;
  std::uint64_t nonce_;
  std::uint64_t counter_ = 0;
  std::array<std::uint8_t, 512> buffer_{};
  std::size_t pos_ = 512;
};

// Attack and evaluation randomness: the ChaCha20 key BLAKE2b-256(key = "hwm attack seed v1", message = seed as
// 8 little-endian bytes), so an attack with --seed S gives the same bytes on any machine.
Key32 seed_key(std::uint64_t seed);

// Keyed Fisher-Yates permutation of 0 .. n-1 (perm[i] for i from n-1 down to 1 swaps i with below(i + 1)).
std::vector<int> keyed_permutation(const Key32& key, int n, std::uint64_t stream_id = 0);

}  // namespace hwm
