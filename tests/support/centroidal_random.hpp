// tests/support/centroidal_random.hpp: random centroidal models, states and controls for the tests of
// centroidal/ (dynamics and RK4), drawn from a seeded Rng so that every test is reproducible.
#pragma once

#include "proxima/centroidal/dynamics.hpp"
#include "proxima/core/random.hpp"

namespace proxima {
namespace test {

/// A model of mass in [30, 100] kg with n contact points, x and y in [-0.3, 0.3] m, z in [0, z_max] m.
inline CentroidalModeld random_centroidal_model(Rng& rng, int n, double z_max) {
  CentroidalModeld::Points P(3, n);
  for (int k = 0; k < n; ++k)
    P.col(k) << rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0, z_max);
  return CentroidalModeld(rng.uniform(30, 100), P);
}

/// A state with every entry in [-1, 1], the CoM height shifted by 0.9 m.
inline CentroidalModeld::State random_centroidal_state(Rng& rng) {
  CentroidalModeld::State x;
  for (int i = 0; i < 9; ++i) x(i) = rng.uniform(-1, 1);
  x(2) += 0.9;
  return x;
}

/// Forces in [-40, 40] N per component, 100 N added to each vertical one.
inline CentroidalModeld::Control random_centroidal_control(Rng& rng, const CentroidalModeld& m) {
  CentroidalModeld::Control u(m.nu());
  for (int i = 0; i < u.size(); ++i) u(i) = rng.uniform(-40, 40) + (i % 3 == 2 ? 100.0 : 0.0);
  return u;
}

}  // namespace test
}  // namespace proxima
