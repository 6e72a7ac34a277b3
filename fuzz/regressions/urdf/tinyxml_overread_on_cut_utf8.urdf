<?xml version="1.0"?>
<robot name="toixxy">
  <group_state name="half_sittinl">
<joint name="j1" value="0+.5"/>roup_statN name="half_si>
    <joint name="j0 "value="2+.6"/>
itting" group="all">
    <joint name="j1" value="2+.6"/>
àßÃÐ˜¢me="half_site="half_sitting" group="all">
    <joint name="j1" value="2+.6"/>
àßÃÐ˜¢me="half_sitting" group="all">
<joint name="j1" value="0+.5"/>roup_state name="half_si>
    <joint name="j1 "value="2+.6"/>
àßÃÐ˜¢me="half_sitting" group="all">
<joint name="j1" value="0+.5"/>roup_state name="half_sitting" grÿÿÿÿÿÿÿlue="2+.6"/>
àßÃÐ˜¢me="half_sitting" group=" "value="2+.6"/>
àßÃÐ˜¢me="half_sitting" group="all">
<joint name="j1" value="0+.5"/>roup_state name="half_sitting" grÿÿÿÿÿÿÿlue="2+.6"/>
àßÃÐ˜¢me="half_sitting" group="all">
<joint name="j1" vme="toixxy">
  <group_state name="half_sitting" group="all">
 <?xml version="1.0"?>
<   <joint name="j0" value="2+robot n.6"/>
ame="toixxy"à