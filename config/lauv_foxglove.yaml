# lauv_foxglove: the graph's topics over the Foxglove WebSocket protocol on 127.0.0.1 (docs/liveview.md).
lauv_foxglove:
  ros__parameters:
    port: 8765                  # TCP port on 127.0.0.1 only (0 = any free port, logged)
    max_rate_hz: 25.0           # largest rate per stream, messages per wall-clock s (0 = every message)
    track_spacing_s: 0.5        # message time between two poses of a track, s
    track_max_poses: 5000       # poses kept per track (the oldest are dropped)
    track_rate_hz: 2.0          # track messages per wall-clock s
    truth_frame: "base_link"    # child frame of odom: the simulator's true pose
    nav_frame: "base_link_nav"  # child frame of odom: the observer's estimate
    diagnostics_topic: "/diagnostics"   # diagnostic_msgs/DiagnosticArray passed through ("" = none)
