"""auv_fsmc: fuzzy sliding mode tracking control of AUVs (Sun et al.) for ROS 2.

`auv_fsmc.core` is the ROS-free guidance, navigation and control core;
`auv_fsmc.nodes` holds the thin ROS 2 adapters around it.
"""
__version__ = "0.1.0"
