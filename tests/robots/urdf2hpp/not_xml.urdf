<?xml version="1.0"?>
<!-- Error case: not well-formed XML (the <robot> element is never closed). -->
<robot name="toy">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
  </link>
