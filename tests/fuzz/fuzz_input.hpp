// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

/// Helpers shared by the fuzz harnesses of tests/fuzz (docs/reliability.md).
namespace halemu::fuzz {

/// Reads values off the fuzzer's bytes; past the end every read gives zeros.
class FuzzInput {
 public:
  /// Reads from `size` bytes at `data` (not copied: they must outlive the reader).
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  /// True while unread bytes remain.
  bool More() const { return pos_ < size_; }
  /// Bytes not read yet.
  size_t Remaining() const { return size_ - pos_; }
  /// The next byte (0 past the end).
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  /// The next n <= 8 bytes as a little-endian unsigned integer.
  uint64_t Uint(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(Byte()) << (8 * i);
    return v;
  }
  /// The next four bytes as the bits of a float (any value: NaN, infinities, denormals).
  float FloatBits() {
    const auto bits = static_cast<uint32_t>(Uint(4));
    float f = 0.0F;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  /// Copies up to n bytes into out; returns how many were left to copy.
  size_t Bytes(uint8_t* out, size_t n) {
    const size_t k = n < Remaining() ? n : Remaining();
    if (k > 0) std::memcpy(out, data_ + pos_, k);
    pos_ += k;
    return k;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace halemu::fuzz

/// A property of the harness: prints what failed and aborts (libFuzzer keeps the input as a
/// crash artifact; the replay test fails with SIGABRT).
#define FUZZ_CHECK(cond, ...)                                                     \
  do {                                                                            \
    if (!(cond)) {                                                                \
      std::fprintf(stderr, "%s:%d: property violated: %s: ", __FILE__, __LINE__, \
                   #cond);                                                        \
      std::fprintf(stderr, __VA_ARGS__);                                          \
      std::fprintf(stderr, "\n");                                                 \
      std::abort();                                                               \
    }                                                                             \
  } while (0)
