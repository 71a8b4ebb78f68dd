#pragma once
// Philox 4x32-10 (Salmon et al., SC'11) and the standard normal draws built on it. The same
// integer and float operations, in the same order and without FMA contraction, run in
// shaders/philox.glsl, so CPU and GPU draw bit-identical epsilons.
#include <array>
#include <cstdint>

namespace emovae::nn {

std::array<uint32_t, 4> philox4x32_10(std::array<uint32_t, 4> counter, std::array<uint32_t, 2> key);

// The epsilon of element `element` of random stream `stream` at training step `step`.
// Each Philox block yields four normals (two Box-Muller pairs); element e uses block e / 4.
float normal_draw(uint64_t seed, uint64_t step, uint32_t stream, uint32_t element);

// The transcendental pieces, exposed for their accuracy tests.
float philox_log(float x);   // natural log, x > 0 normal
float philox_sqrt(float x);  // x >= 0
void philox_sincos_turns(float turns, float& s, float& c);  // sin and cos of 2*pi*turns, turns in [0, 1)

}  // namespace emovae::nn
