// stairs_talos_handrail: experiment 3: TALOS climbs four 15-cm steps holding the handrail (examples/scenarios/talos_handrail_15cm.json).
// Options and outputs: examples/stairs/stairs_main.cpp; the formulation: docs/ocp.md.
#include "stairs/stairs_main.hpp"

int main(int argc, char** argv) {
  return proxima::examples::stairs_main(argc, argv, "stairs_talos_handrail", "talos_handrail_15cm.json");
}
