"""ROS 2 nodes of lauv_control (message/parameter plumbing around lauv_control.core)."""
