"""ROS 2 adapters: each node translates messages and parameters and calls the core."""
