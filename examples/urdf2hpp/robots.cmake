# The urdf2hpp command lines that generate the shipped robot headers. Used by the
# `regenerate_robots` target and by the test that checks the shipped headers are its output.
#
# Grasp frames (the gripper end-effector frames): origin at the centre of the grasp, x along the
# grasped rail, z along the forearm pointing out of the hand (docs/scenarios.md, handrail grasp).
#  TALOS: 0.10 m beyond gripper_*_base_link along the hand (between the fingertips, which reach
#         0.12 m), z flipped (the URDF z points back up the forearm); the fingers close along y, so
#         the rail runs along x.
#  HRP-2: at r_gripper / l_gripper (the hpp-rbprm contact offset, 0.1075 m under the wrist), z flipped;
#         the 1-DoF hand closes about y, so the rail runs along the URDF y: roll pi, yaw pi/2.
set(PROXIMA_TALOS_URDF2HPP_ARGS
    --urdf talos/urdf/talos_reduced.urdf --srdf talos/srdf/talos.srdf --name talos --posture half_sitting
    --frame gripper_right_grasp=gripper_right_base_link:0,0,-0.1,pi,0,0
    --frame gripper_left_grasp=gripper_left_base_link:0,0,-0.1,pi,0,0
    --rf right_sole_link --lf left_sole_link --rh gripper_right_grasp --lh gripper_left_grasp
    --package example-robot-data/robots/talos_data=talos
    --source "TALOS (PAL Robotics). talos_reduced.urdf and talos.srdf from Gepetto/example-robot-data|@39aa94379908fa743da90b21dc9e1fb8308f746b (robots/talos_data, LGPL-3.0), collision meshes from the same|commit. Provenance in data/robots/SOURCES.md.")
set(PROXIMA_HRP2_URDF2HPP_ARGS
    --urdf hrp2/derived/hrp2_klampt_derived.urdf --srdf hrp2/derived/hrp2_klampt_derived.srdf --name hrp2
    --posture half_sitting --frame r_gripper_grasp=r_gripper:0,0,0,pi,0,pi/2
    --frame l_gripper_grasp=l_gripper:0,0,0,pi,0,pi/2
    --rf r_sole --lf l_sole --rh r_gripper_grasp --lh l_gripper_grasp --never-samples 100000 --seed 1
    --source "HRP-2 (AIST/Kawada), the best public substitute: no official HRP-2 URDF is public (LAAS's hrp2_14|description is private). hrp2_klampt_derived.urdf: kinematics, masses and CoMs of Klampt's hrp2.rob|(krishauser/Klampt @6e665f9, BSD-3, numbers from the AIST HRP-2 model), joint limits of LAAS HRP-2 No.14|(stack-of-tasks/sot-torque-control @3fd593b), CHEST_JOINT0 z = 0.3507 from hpp-rbprm-robot-data, collision|boxes fitted to Klampt's meshes, half_sitting from stack-of-tasks/sot-hrp2. Provenance in|data/robots/SOURCES.md.")
