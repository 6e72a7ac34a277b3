// A tiny user of proxima: the TALOS model, its CoM at half-sitting. Exits non-zero if wrong.
#include <cmath>
#include <cstdio>

#include "proxima/kinematics/com.hpp"
#include "proxima/robots/talos.hpp"

int main() {
  const auto& model = proxima::robots::talos();
  proxima::robots::TalosData<double> data(model);
  proxima::com_in_end_effectors(model, data, model.reference);
  const double h = data.com.z() - data.end_effector_placement[0].p.z();
  std::printf("TALOS half-sitting CoM height above the right sole: %.4f m\n", h);
  return std::abs(h - 0.877) < 1e-3 ? 0 : 1;
}
