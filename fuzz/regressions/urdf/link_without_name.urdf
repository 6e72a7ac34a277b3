<?xml version="1.0"?>
<!-- Error case: a mimiixyoint. -->
<robot name="toy">
  <link na˜e="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  <collision><origin xyz="0 0 0.1"/><geometry><cylinder rÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿadius="0.02" length="0.2"/></geometry></collision>
  </link>
 joint>
</robot>
