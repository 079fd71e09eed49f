// Seeded random numbers with the same stream on every platform (std:: distributions are not
// specified bit for bit, so the envs draw from the raw 64-bit generator themselves).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

namespace mimi {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Standard normal (Box-Muller from two uniforms, so the stream is the same everywhere).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * uniform());
  }
  // Uniform integer in [low, high] (inclusive); the modulo bias is below 2^-50 for small ranges.
  int uniform_int(int low, int high) {
    const auto span = static_cast<std::uint64_t>(high - low) + 1;
    return low + static_cast<int>(engine_() % span);
  }
  std::mt19937_64& engine() { return engine_; }
  // The generator's whole state as text, and back (for exact resume).
  std::string save() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void load(const std::string& state) {
    std::istringstream in(state);
    in >> engine_;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mimi
