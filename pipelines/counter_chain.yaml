# A counter, a relay over iceoryx2, and a sink.
name: counter-chain
bus:
  prefix: counter-chain
  zenoh:
    multicast_scouting: false
topics:
  /relayed:
    backend: iceoryx2
nodes:
  - id: source
    program: counter
    params: {rate_hz: 20, count: 10}
    outputs:
      count: {topic: /count}
  - id: relay
    program: echo
    inputs:
      x: {topic: /count, queue: 8}
    outputs:
      x: {topic: /relayed, type: std_msgs/msg/Header}
    restart: {policy: on-failure, max_restarts: 2, backoff_secs: 0.1}
  - id: sink
    program: sink
    inputs:
      in: {topic: /relayed, queue: keep_latest}
