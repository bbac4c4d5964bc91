"""ROS 2 nodes of lauv_dynamics: lauv_simulator, lauv_sensors (thin shells over the cores)."""
