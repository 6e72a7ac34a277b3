<?xml version="1.0"?>
<!-- Error case: a link without a name (urdfdom accepts it as ""; found by the fuzz target urdf). -->
<robot name="toy">
  <link>
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
  </link>
</robot>
