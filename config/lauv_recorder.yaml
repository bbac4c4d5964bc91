# lauv_recorder: records every topic of the design (docs/design.md) to one MCAP file (ROS 2 profile).
lauv_recorder:
  ros__parameters:
    output: "run.mcap"          # MCAP file written (closed cleanly on SIGINT/SIGTERM)
    extra_topics: ""            # more topics: names or globs, separated by spaces or commas
    record_all: false           # also every topic under the node namespace
    compression: "zstd"         # zstd | lz4 | none
    chunk_size: 32768           # bytes (uncompressed) per chunk
    max_chunk_age_s: 0.1        # s wall: a chunk is closed and flushed after this (SIGKILL loss bound)
    queue_depth: 1000           # messages, subscription history depth
    discovery_period_s: 0.5     # s, graph poll for extra topics
    metadata_file: ""           # JSON/YAML {record: {key: value}} stored as MCAP metadata at start
    metadata_json: ""           # the same as a JSON string
    lockstep: false             # lockstep run: sensors/* reliable; false: best effort (records best-effort drivers too)
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      expected_rate_hz: 50.0         # Hz, the graph's control rate (streams that run once per period)
