// Seeded randomness with results that do not depend on the standard library's distributions.
#pragma once

#include <cstdint>
#include <random>

namespace mimi {

// Uniform integer in [0, n) (Lemire's multiply-shift; the bias is below n / 2^64).
inline std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  return static_cast<std::uint64_t>((static_cast<unsigned __int128>(rng()) * n) >> 64);
}

// Uniform float in [lo, hi) from the top 24 bits of one draw.
inline float uniform_float(std::mt19937_64& rng, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(rng() >> 40) * 0x1.0p-24f;
}

// Fisher-Yates shuffle of any random-access range of indices.
template <typename Range>
void shuffle_in_place(Range& r, std::mt19937_64& rng) {
  for (long i = static_cast<long>(r.size()) - 1; i > 0; --i) {
    const long j = static_cast<long>(uniform_index(rng, static_cast<std::uint64_t>(i) + 1));
    std::swap(r[i], r[j]);
  }
}

}  // namespace mimi
