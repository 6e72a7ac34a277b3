<?xml version="1.0"?>
<!-- Error case: a name cut in the middle of a UTF-8 sequence (TinyXML read past the text; found by the fuzz target urdf). -->
<robot name="toy">
  <link name="baseà