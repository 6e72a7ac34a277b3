// stairs_hrp2: experiment 1 of the paper: HRP-2 climbs six 10-cm steps on two feet (examples/scenarios/hrp2_stairs_10cm.json).
// Options and outputs: examples/stairs/stairs_main.cpp; the formulation: docs/ocp.md.
#include "stairs/stairs_main.hpp"

int main(int argc, char** argv) {
  return proxima::examples::stairs_main(argc, argv, "stairs_hrp2", "hrp2_stairs_10cm.json");
}
