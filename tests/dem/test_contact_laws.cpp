// The contact laws on their own, outside any kernel: each normal law's force is the derivative of its
// energy, the force clip decides whether the damping may pull, and the tangential spring sticks and
// slides as docs/physics.md §5 says.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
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

}  // namespace
}  // namespace pipeflow::dem
