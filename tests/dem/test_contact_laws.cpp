// The contact laws on their own, outside any kernel: each normal law's force is the derivative of its
// energy, the force clip decides whether the damping may pull, and the tangential spring sticks and
// slides as docs/physics.md §5 says.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "dem/contact_laws.h"
#include "dem/contact_params.h"

namespace pipeflow::dem {
namespace {

constexpr double kR = 0.6e-3;

double sphere_mass() { return 4.0 / 3.0 * std::numbers::pi * kR * kR * kR * Material{}.density; }

// Every option of the kernel table's normal slot.
template <class Law>
class NormalLaw : public ::testing::Test {};
using NormalLaws = ::testing::Types<HertzNormal>;
TYPED_TEST_SUITE(NormalLaw, NormalLaws);

template <class Law>
double force(const ContactParams& p, double xi) {
  return Law::force(p, xi, std::sqrt(xi));
}

TYPED_TEST(NormalLaw, ForceIsTheDerivativeOfTheEnergy) {
  using Law = TypeParam;
  constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
  constexpr double kRelativeStep = 1e-4;
  const Material m;
  const double mass = sphere_mass();
  for (const ContactParams& p : {make_contact_params(m, kR, mass, kR, mass), make_contact_params(m, kR, mass, 0, 0)}) {
    EXPECT_EQ(Law::energy(p, 0.0), 0.0);  // nothing stored at first touch
    // From far below the smallest compression of a slow impact up to the default overlap guard.
    for (double xi = 1e-10; xi < 0.75 * kR; xi *= 1.5) {
      const double h = kRelativeStep * xi;
      const double up = xi + h, down = xi - h;  // up - down is exact, the step actually taken
      const double derivative = (Law::energy(p, up) - Law::energy(p, down)) / (up - down);
      const double f = force<Law>(p, xi);
      // The central difference is off by f''(c) h^2 / 6 for some c within the step; f'' from the second
      // difference of f itself, with a factor 2 for its change over the step. Rounding: each U is good
      // to a few ulps, which the difference divides by 2h, and f to a few ulps.
      const double f2 = (force<Law>(p, up) - 2 * f + force<Law>(p, down)) / (h * h);
      const double truncation = 2 * std::abs(f2) * h * h / 6;
      const double rounding = 8 * kEpsilon * (Law::energy(p, xi) / h + f);
      EXPECT_NEAR(derivative, f, truncation + rounding) << "xi = " << xi;
      ASSERT_LT(truncation + rounding, 1e-8 * f) << "xi = " << xi;  // the check stays tight
    }
  }
}

// A pair separating at 1 m/s with a small overlap, where the damping outweighs the elastic force, and a
// long tangential history, so that friction slides at its cap.
struct PullingContact {
  Material material;
  ContactParams params;
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  double xi = 1e-7;
  Eigen::Vector3d v_rel = Eigen::Vector3d::UnitX();
  PullingContact() {
    material.normal_damping = NormalDamping::constant_restitution;
    params = make_contact_params(material, kR, sphere_mass(), kR, sphere_mass());
  }
  template <class Clip>
  ContactForce force() const {
    Eigen::Vector3d shear(0, 1e-3, 0);
    return contact_force<ConstantRestitutionDamping, CapOnSpring, HertzNormal, Clip>(
        params, n, xi, v_rel, Eigen::Vector3d::Zero(), shear, 0);
  }
};

TEST(ForceClip, OnlyTheUnclippedForcePullsAndItsFrictionIsCappedByItsMagnitude) {
  const PullingContact c;
  const double sqrt_xi = std::sqrt(c.xi);
  double gn, gt;
  ConstantRestitutionDamping::coefficients(c.params, sqrt_xi, gn, gt);
  const double pull = HertzNormal::force(c.params, c.xi, sqrt_xi) - gn * c.v_rel.dot(c.n);
  ASSERT_LT(pull, 0);

  const ContactForce clipped = c.force<ClipAtZero>();
  EXPECT_EQ(clipped.total, Eigen::Vector3d::Zero());  // no normal force, so no friction either

  const ContactForce unclipped = c.force<NoClip>();
  EXPECT_DOUBLE_EQ(unclipped.total.dot(c.n), pull);
  EXPECT_NEAR(unclipped.tangential.norm(), c.material.friction * -pull, 1e-12 * -pull);
}

// A particle-particle contact of the paper's material at an overlap of 1 um, sheared along y, with the
// constants of docs/physics.md §4.4 and §5: k_t = 8 G* sqrt(R_eff xi), gamma_t = A_t sqrt(R_eff xi).
struct ShearedContact {
  ContactParams params = make_contact_params(Material{}, kR, sphere_mass(), kR, sphere_mass());
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  double xi = 1e-6;
  Eigen::Vector3d vt{0, 1e-3, 0};
  double root = std::sqrt(3.0e-4 * xi);  // sqrt(R_eff xi)
  double kt = 9.164223e7 * root;
  double gamma_t = 775.93 * root;
  double cap = 0.5 * 1.225276e6 * std::pow(xi, 1.5);  // mu f_n, no normal velocity

  ContactForce force(Eigen::Vector3d& shear) const {
    return contact_force<ViscoelasticDamping, CapOnTotal>(params, n, xi, vt, Eigen::Vector3d::Zero(), shear, 0);
  }
};

TEST(TangentialSpring, SticksWithTheMindlinStiffnessAndTheTangentialDamping) {
  const ShearedContact c;
  Eigen::Vector3d shear(0, 1e-8, 0);
  const Eigen::Vector3d expected = -c.kt * shear - c.gamma_t * c.vt;
  ASSERT_LT(expected.norm(), 0.1 * c.cap);  // sticking
  const ContactForce f = c.force(shear);
  EXPECT_NEAR(f.tangential.y(), expected.y(), 1e-5 * expected.norm());  // A_t to five digits
  EXPECT_EQ(shear, Eigen::Vector3d(0, 1e-8, 0));  // the history is kept while sticking (dt = 0)
}

TEST(TangentialSpring, SlidesOnTheCapWithTheSpringThatGivesItTogetherWithTheDamping) {
  const ShearedContact c;
  Eigen::Vector3d shear(0, 1e-6, 0);
  ASSERT_GT(c.kt * shear.norm(), 2 * c.cap);  // sliding
  const ContactForce f = c.force(shear);
  EXPECT_NEAR(f.tangential.norm(), c.cap, 1e-6 * c.cap);
  EXPECT_LT(f.tangential.y(), 0);
  // The reset history with the damping gives the capped force (eqn 4), so the next step sticks at the cap.
  const Eigen::Vector3d resumed = -c.kt * shear - c.gamma_t * c.vt;
  EXPECT_NEAR((resumed - f.tangential).norm(), 0, 1e-6 * c.cap);
}

// The kernels compute contacts two at a time (dem/lanes.h): each lane must give its contact the bits it
// has alone, whatever the other lane holds, as the runs' bit-for-bit reproducibility rests on it.
std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

void expect_same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a[k]), bits(b[k])) << "component " << k << ": " << a[k] << " " << b[k];
}

template <class Damping, class Tangential, class Clip>
void expect_lanes_independent() {
  const Material m;
  const ContactParams p = make_contact_params(m, kR, sphere_mass(), kR, sphere_mass());
  // One contact slides (a long history), the other sticks (a short one); each beside the other and alone.
  const Eigen::Vector3d n_a = Eigen::Vector3d(1, 2, 3).normalized(), n_b = Eigen::Vector3d(-2, 0.5, 1).normalized();
  const double xi_a = 1e-6, xi_b = 3e-7;
  const Eigen::Vector3d v_a(-3e-3, -1e-3, -2e-3), v_b(2e-3, -4e-3, -0.5e-3);
  const Eigen::Vector3d spin_a(1e-4, 0, 2e-4), spin_b(0, -3e-4, 1e-4);
  const Eigen::Vector3d shear_a(0, 1e-5, -2e-5), shear_b(1e-9, 0, 2e-9);
  const double dt = 6e-7;  // both approach, slowly enough for b to stay below its cap
  Lanes3 shear = lanes(shear_a, shear_b);
  const LaneContact both = contact_force<Damping, Tangential, HertzNormal, Clip>(
      p, lanes(n_a, n_b), Lanes{xi_a, xi_b}, lanes(v_a, v_b), lanes(spin_a, spin_b), shear, dt);
  Eigen::Vector3d alone_shear_a = shear_a, alone_shear_b = shear_b;
  const ContactForce alone_a = contact_force<Damping, Tangential, HertzNormal, Clip>(p, n_a, xi_a, v_a, spin_a,
                                                                                    alone_shear_a, dt);
  const ContactForce alone_b = contact_force<Damping, Tangential, HertzNormal, Clip>(p, n_b, xi_b, v_b, spin_b,
                                                                                    alone_shear_b, dt);
  expect_same_bits(lane(both.total, 0), alone_a.total);
  expect_same_bits(lane(both.total, 1), alone_b.total);
  expect_same_bits(lane(shear, 0), alone_shear_a);
  expect_same_bits(lane(shear, 1), alone_shear_b);
  // The two took different branches of the cap: the history of the sliding one was reset, the other's kept
  // apart from its step along the tangent plane.
  EXPECT_LT(alone_shear_a.norm(), 0.5 * shear_a.norm());
  EXPECT_GT(alone_shear_b.norm(), 0.5 * shear_b.norm());
}

TEST(ContactLanes, EachLaneGivesItsContactTheBitsItHasAlone) {
  {
    SCOPED_TRACE("the paper's model");
    expect_lanes_independent<ViscoelasticDamping, CapOnTotal, ClipAtZero>();
  }
  SCOPED_TRACE("LIGGGHTS' model");
  expect_lanes_independent<ConstantRestitutionDamping, CapOnSpring, NoClip>();
}

TEST(ContactLanes, TheClipAndTheMagnitudeRoundAsStdMaxAndStdAbs) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (const double value : {-1.5, -0.0, 0.0, 2.5e-300, kNaN, -std::numeric_limits<double>::infinity()}) {
    const Lanes clipped = positive_part(Lanes{value, 1.0});
    EXPECT_EQ(bits(clipped[0]), bits(std::max(0.0, value))) << value;
    EXPECT_EQ(clipped[1], 1.0);
    const Lanes size = magnitude(Lanes{2.0, value});
    EXPECT_EQ(bits(size[1]), bits(std::abs(value))) << value;
    EXPECT_EQ(size[0], 2.0);
  }
}

}  // namespace
}  // namespace pipeflow::dem
