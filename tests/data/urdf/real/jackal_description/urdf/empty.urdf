<?xml version="1.0"?>
<robot xmlns:xacro="http://ros.org/wiki/xacro">
</robot>
