// SPDX-License-Identifier: Apache-2.0
// The random streams of Monte Carlo trials: SplitMix64 seeds and draws, standard normal deviates
// by a ziggurat, and the draws simulate.cc's noise models are made of, all header-only so that a
// trial's draws inline into its loop.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace p4pcal::internal {

inline uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Standard normal deviates by Marsaglia & Tsang's ziggurat (J. Stat. Softw. 5(8), 2000), 256
// layers in double precision: 99% of draws cost one 64-bit draw, a multiply and a compare, where
// std::normal_distribution's polar method spent a logarithm and a square root on every pair (a
// fifth of a Monte Carlo trial). Exact in distribution: the layers cover the density, the
// wedges are accepted against the density itself and the tail (|x| > R) is sampled exactly.
class Ziggurat {
 public:
  static const Ziggurat& Tables() {
    static const Ziggurat tables;
    return tables;
  }

  template <typename Engine>
  double operator()(Engine& engine) const {
    for (;;) {
      const uint64_t bits = engine();
      const int i = static_cast<int>(bits & 0xff);
      const double u = 2.0 * static_cast<double>(bits >> 11) * 0x1.0p-53 - 1.0;  // [-1, 1)
      const double x = u * x_[i];
      if (std::abs(x) < x_[i + 1]) return x;  // inside the layer's rectangle under the next one
      if (i == 0) return Tail(engine, u < 0);
      const double y = f_[i + 1] + (f_[i] - f_[i + 1]) * Uniform(engine);
      if (y < std::exp(-0.5 * x * x)) return x;
    }
  }

 private:
  static constexpr double kR = 3.6541528853610088;       // where the tail starts
  static constexpr double kArea = 0.00492867323399;     // of each layer (unnormalised density)

  Ziggurat() {
    const auto f = [](double x) { return std::exp(-0.5 * x * x); };
    x_[0] = kArea / f(kR);  // the base layer: a rectangle of the same area, the tail beyond R
    x_[1] = kR;
    for (int i = 2; i < 256; ++i) x_[i] = std::sqrt(-2.0 * std::log(kArea / x_[i - 1] + f(x_[i - 1])));
    x_[256] = 0.0;
    for (int i = 0; i <= 256; ++i) f_[i] = f(x_[i]);
  }
  template <typename Engine>
  static double Uniform(Engine& engine) {
    return static_cast<double>(engine() >> 11) * 0x1.0p-53;  // [0, 1)
  }
  // Marsaglia's tail method: R + x with x ~ Exp(R), accepted with probability exp(-x^2 / 2).
  template <typename Engine>
  static double Tail(Engine& engine, bool negative) {
    for (;;) {
      const double x = -std::log1p(-Uniform(engine)) / kR;
      const double y = -std::log1p(-Uniform(engine));
      if (2.0 * y >= x * x) return negative ? -(kR + x) : kR + x;
    }
  }

  double x_[257];
  double f_[257];
};

// One trial's random stream: SplitMix64 (Steele, Lea & Flood 2014) from the trial's seed, a
// UniformRandomBitGenerator that costs one add and three multiply-xor-shifts per draw and
// nothing to seed (a std::mt19937_64 per trial spent a third of the Monte Carlo seeding its
// 312-word state). Gaussian draws by the ziggurat above.
class TrialNoise {
 public:
  using result_type = uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  explicit TrialNoise(uint64_t seed) : state_(seed) {}
  result_type operator()() { return SplitMix(state_ += 0x9E3779B97F4A7C15ull); }

  double Gaussian() { return Ziggurat::Tables()(*this); }                    // N(0, 1)
  double Uniform(double half_width) {                                        // U(-h, h)
    return std::uniform_real_distribution<double>(-half_width, half_width)(*this);
  }
  bool Bit() { return ((*this)() & 1) != 0; }

 private:
  uint64_t state_;
};

}  // namespace p4pcal::internal
