# lauv_replay: republishes an MCAP recording on its original topics with its original timing.
lauv_replay:
  ros__parameters:
    input: ""                   # MCAP file to replay (required)
    rate: 1.0                   # playback speed factor
    loop: false                 # start again at the end
    start_offset_s: 0.0         # s, skip this much of the recording
    clock: false                # publish /clock from the recording's log times
    topics: ""                  # only these topics: names or globs, separated by spaces or commas
    remap: ""                   # from:=to pairs, separated by spaces or commas
    wait_for_subscribers_s: 0.0 # s, wait (wall) for a subscriber on every replayed topic first
    consumers: ""               # node names (name or /ns/name) wait_for_subscribers_s waits for, not any subscriber
    partial: false              # accept a truncated recording (replay what is recoverable)
