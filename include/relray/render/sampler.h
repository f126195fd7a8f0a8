// Deterministic, counter-based sampling: every random number is a pure function of
// (seed, pixel, sample, dimension), so an image does not depend on the thread count or
// the order in which tiles run.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>

namespace relray::render {

// 64-bit mixing hash of a key (the SplitMix64 / MurmurHash3 finaliser).
std::uint64_t mix64(std::uint64_t x);
// Uniform double in [0, 1) from (seed, a, b, c).
double uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c);

// Sample s of n of a correlated multi-jittered pattern in [0, 1)^2 (Kensler 2013,
// "Correlated Multi-Jittered Sampling"): stratified in x and y jointly and in each
// dimension on its own, for any n. `pattern` selects an independent scramble.
glm::dvec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t pattern);

} // namespace relray::render
