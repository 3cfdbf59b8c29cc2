#pragma once

#include <cstdint>

namespace semexp {

// SplitMix64: a bijective 64-bit mixer, used to derive independent seeds from the run's one
// seed (e.g. per iteration), so any iteration's random stream can be recreated alone.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The seed of stream `stream` (e.g. an iteration index) of a run seeded with `seed`.
inline uint64_t StreamSeed(uint64_t seed, uint64_t stream) {
  return SplitMix64(SplitMix64(seed) ^ SplitMix64(stream + 0x5eed));
}

}  // namespace semexp
