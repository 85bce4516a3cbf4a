#include "keys/keys.h"

#include <sodium.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>

#include "core/error.h"

namespace hwm {

namespace {
void ensure_sodium() {
  static const int ok = sodium_init();
  if (ok < 0) throw Error("libsodium failed to initialise");
}
constexpr char kDomain[] = "hwm watermark master key v1";
constexpr char kKdfContext[crypto_kdf_CONTEXTBYTES + 1] = "hwm-keys";
}  // namespace

Keys Keys::from_bytes(const std::uint8_t* data, std::size_t size) {
  ensure_sodium();
  Keys k;
  // master = BLAKE2b-256(key = "hwm watermark master key v1", message = secret bytes)
  crypto_generichash(k.master_.data(), k.master_.size(), data, size, reinterpret_cast<const unsigned char*>(kDomain),
                     sizeof kDomain - 1);
  for (int id = 1; id <= 8; ++id)
    crypto_kdf_derive_from_key(k.sub_[id].data(), 32, static_cast<std::uint64_t>(id), kKdfContext, k.master_.data());
  return k;
}

Keys Keys::from_passphrase(const std::string& passphrase) {
  if (passphrase.empty()) throw ParameterError("the key must not be empty");
  return from_bytes(reinterpret_cast<const std::uint8_t*>(passphrase.data()), passphrase.size());
}

Keys Keys::from_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParameterError(path + ": cannot read the key file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw ParameterError(path + ": the key file is empty");
  return from_bytes(bytes.data(), bytes.size());
}

Key32 seed_key(std::uint64_t seed) {
  ensure_sodium();
  static constexpr char kSeedDomain[] = "hwm attack seed v1";
  std::uint8_t le[8];
  for (int i = 0; i < 8; ++i) le[i] = static_cast<std::uint8_t>(seed >> (8 * i));
  Key32 k{};
  crypto_generichash(k.data(), k.size(), le, sizeof le, reinterpret_cast<const unsigned char*>(kSeedDomain),
                     sizeof kSeedDomain - 1);
  return k;
}

KeyedStream::KeyedStream(const Key32& key, std::uint64_t stream_id) : key_(key), nonce_(stream_id) {
  ensure_sodium();
}

void KeyedStream::refill() {
  unsigned char nonce[crypto_stream_chacha20_NONCEBYTES];
  for (int i = 0; i < 8; ++i) nonce[i] = static_cast<unsigned char>(nonce_ >> (8 * i));
  static const std::array<std::uint8_t, 512> zeros{};
  crypto_stream_chacha20_xor_ic(buffer_.data(), zeros.data(), buffer_.size(), nonce, counter_, key_.data());
  counter_ += buffer_.size() / 64;
  pos_ = 0;
}

std::uint64_t KeyedStream::next_u64() {
  if (pos_ + 8 > buffer_.size()) refill();
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | buffer_[pos_ + i];
  pos_ += 8;
  return v;
}

std::uint64_t KeyedStream::below(std::uint64_t n) {
  if (n <= 1) return 0;
  // Largest multiple of n that fits: reject words above it.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t x;
  do x = next_u64();
  while (x >= limit);
  return x % n;
}

std::vector<int> keyed_permutation(const Key32& key, int n, std::uint64_t stream_id) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  KeyedStream s(key, stream_id);
  for (int i = n - 1; i >= 1; --i) std::swap(p[i], p[s.below(static_cast<std::uint64_t>(i) + 1)]);
  return p;
}

}  // namespace hwm
