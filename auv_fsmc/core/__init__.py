"""ROS-free GNC core: vehicle models, integration, disturbances, LOS guidance,
SMC/FSMC, metrics and a closed-loop simulator. Nothing here imports rclpy.

Conventions (Fossen 2011): world frame NED, body frame FRD, SI units, angles in rad.
"""
