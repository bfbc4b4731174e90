# Parameters of the rosbag2 recorder node (vla_bringup.recorder_node). All read-only.
# ROS params-file form so it works in any namespace.
/**/recorder:
  ros__parameters:
    # Output rosbag2 directory; empty: bags/vla_<UTC date-time> under the working dir.
    # The recorder refuses to overwrite an existing path.
    bag_path: ""
    # Topics to record (relative names resolve in the recorder's namespace);
    # [""] = every topic discovered in the graph.
    topics: [""]
    # Never recorded (rosout/parameter events are bookkeeping, not the antenna's data).
    exclude_topics: ["/rosout", "/parameter_events"]
    # 'mcap' (ROS 2 Jazzy's default storage) or 'sqlite3'.
    storage: mcap
    # [s] period of graph re-discovery: new topics and restarted nodes are picked up
    # within this time (0.1 s, as ros2 bag record's polling: a topic's messages before
    # its subscription are not recorded).
    discovery_period_s: 0.1
    # [messages] subscription history per topic: the plant's sensors arrive at 50 Hz per
    # axis, so 1000 holds 20 s of backlog before a KEEP_LAST reader drops the oldest.
    queue_depth: 1000
    # [s] after SIGINT/SIGTERM keep taking queued messages for at most this long (it
    # stops earlier once none arrived for 0.25 s), then close the bag. Well inside the
    # runner's 8 s SIGINT -> SIGTERM escalation.
    shutdown_drain_s: 2.0
    flush_period_s: 0.5              # [s] the bag goes to disk this often: the most a SIGKILL loses
    # [s] live: the subscriptions are taken in batches this often, each message stamped
    # with the time DDS received it (the executor's per-message dispatch is most of the
    # recorder's CPU); 0, and always in sim time: one callback per message.
    take_period_s: 0.05
