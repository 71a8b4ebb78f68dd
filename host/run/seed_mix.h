#pragma once
// SplitMix64's finaliser: derives independent generator seeds from (seed, epoch, batch, ...),
// so every draw of training is a function of them alone (what makes --resume exact).
#include <cstdint>

namespace emovae::run {

inline uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace emovae::run
