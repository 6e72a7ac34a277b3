// stairs_hrp2_handrail: experiment 2: HRP-2 climbs four 15-cm steps holding the handrail (examples/scenarios/hrp2_handrail_15cm.json).
// Options and outputs: examples/stairs/stairs_main.cpp; the formulation: docs/ocp.md.
#include "stairs/stairs_main.hpp"

int main(int argc, char** argv) {
  return proxima::examples::stairs_main(argc, argv, "stairs_hrp2_handrail", "hrp2_handrail_15cm.json");
}
