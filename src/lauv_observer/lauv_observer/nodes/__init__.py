"""ROS 2 nodes of lauv_observer (message <-> core conversion only)."""
