#pragma once
// Two contacts at once: the contact laws run on pairs of doubles, one contact in each lane. A contact's
// law is one long chain of square roots and divisions (some 40 ns), so two independent chains sharing
// each instruction take little longer than one. On x86-64 a pair is SSE2's packed double. Each lane
// rounds as the same operation on one double does, so a contact has the same bits in either lane, beside
// any other. Public, as contact_laws.h is, which runs on it.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pipeflow::dem {

using Lanes = double __attribute__((vector_size(2 * sizeof(double))));
using LaneBits = std::int64_t __attribute__((vector_size(2 * sizeof(std::int64_t))));  // a comparison's mask

[[gnu::always_inline]] inline Lanes root(Lanes a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  return Lanes{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}
[[gnu::always_inline]] inline double root(double a) { return std::sqrt(a); }

// where(mask, a, b): a in the lanes where mask is set, else b.
[[gnu::always_inline]] inline Lanes where(LaneBits mask, Lanes a, Lanes b) { return mask ? a : b; }

// |a| with the sign bit cleared, as std::abs does (also of -0).
[[gnu::always_inline]] inline Lanes magnitude(Lanes a) {
  return reinterpret_cast<Lanes>(reinterpret_cast<LaneBits>(a) & ~reinterpret_cast<LaneBits>(Lanes{-0.0, -0.0}));
}

// std::max(0.0, a): a where 0 < a, else +0 (also for -0 and NaN).
[[gnu::always_inline]] inline Lanes positive_part(Lanes a) { return where(Lanes{} < a, a, Lanes{}); }

// A vector of each lane's contact. Sums associate as Eigen's do for a Vector3d ((x + y) + z), so that
// a lane has the bits of the same expression on Eigen's vectors.
struct Lanes3 {
  Lanes x, y, z;
};

[[gnu::always_inline]] inline Lanes3 operator+(const Lanes3& a, const Lanes3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline Lanes3 operator-(const Lanes3& a, const Lanes3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline Lanes3 operator-(const Lanes3& a) { return {-a.x, -a.y, -a.z}; }
[[gnu::always_inline]] inline Lanes3 operator*(Lanes s, const Lanes3& a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline Lanes3 operator/(const Lanes3& a, Lanes s) { return {a.x / s, a.y / s, a.z / s}; }
[[gnu::always_inline]] inline Lanes dot(const Lanes3& a, const Lanes3& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
[[gnu::always_inline]] inline Lanes3 cross(const Lanes3& a, const Lanes3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
[[gnu::always_inline]] inline Lanes3 where(LaneBits mask, const Lanes3& a, const Lanes3& b) {
  return {where(mask, a.x, b.x), where(mask, a.y, b.y), where(mask, a.z, b.z)};
}

// a in lane 0, b in lane 1.
[[gnu::always_inline]] inline Lanes3 lanes(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {Lanes{a.x(), b.x()}, Lanes{a.y(), b.y()}, Lanes{a.z(), b.z()}};
}
[[gnu::always_inline]] inline Eigen::Vector3d lane(const Lanes3& a, int k) { return {a.x[k], a.y[k], a.z[k]}; }

}  // namespace pipeflow::dem
