<?xml version="1.0"?>
<!--
  A fixed object (the paper's iTaSC::FixedObject): one frame, `handle`, placed in the world by its
  SceneElement.location, with no joints.
-->
<robot name="fixed_object">
  <link name="handle"/>
</robot>
