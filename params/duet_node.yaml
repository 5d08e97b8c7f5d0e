# duet-node parameters (ROS 2 parameter file; docs/design.md section 8). Mirrors `NodeParams::default()` except
# `policy`, which names the shipped progressive policy (the built-in default, used when no parameter file
# is found, is no policy).
# Load with `duet-node --params-file params/duet_node.yaml` (the default) or, from a ROS launch file,
# `parameters=["params/duet_node.yaml"]`. Every entry can be changed at run time with the ROS 2 parameter
# services (`ros2 param set /duet/duet_node realtime_factor 0`, or rclpy's AsyncParameterClient).
duet_node:
  ros__parameters:
    # Policy directory (policies/<name>/, relative to the working directory); empty: PD targets are the
    # reference pose itself. The progressive policy distilled from per-pair teachers and a standing teacher:
    # 54.7 mm on the demo (policies/mlp-handshake 57.1), 11 of the 13 real pairs tracked (both held-out
    # second takes among them), stands still on held frames for 10 s (policies/progressive/eval.md).
    policy: "policies/progressive"
    # Two-character clip tracked while nothing streams /duet/reference; empty: the shipped hand-shake.
    demo_motion: ""
    # Control steps per simulated second (the data rate).
    control_rate_hz: 30.0
    # 1 = wall clock, 0 = as fast as possible.
    realtime_factor: 1.0
    # Seconds without an accepted reference frame before on_reference_loss applies.
    reference_timeout_s: 0.5
    # hold | demo | limp
    on_reference_loss: demo
    # MCAP file for the node's own topics; empty: no recording.
    record: ""
    # realtime: a fixed control rate, the latest reference wins. lockstep: one step per accepted
    # /duet/reference frame, its state stamped with the frame's stamp; no frame, no step (docs/node.md).
    stepping: realtime
