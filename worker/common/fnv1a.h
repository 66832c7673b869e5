#pragma once
// 64-bit FNV-1a: the digest of uploaded result files and the basis of the canonical scene hash. Small
// and fixed by its definition, so that server and worker agree without sharing more code.
#include <cstdint>
#include <string_view>

namespace pipeflow {

// Offset basis 14695981039346656037, prime 1099511628211. Continues from `state`, so that several
// pieces hash as their concatenation.
inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ull;
inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t state = kFnv1aOffsetBasis) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  for (const unsigned char byte : bytes) state = (state ^ byte) * kPrime;
  return state;
}

}  // namespace pipeflow
