# The simulated Pepper on its own: camera frames and joint states over iceoryx2 shared memory, the
# commands and scenes it is fed from outside over zenoh (backend: auto). Watch it with `graspflow topic hz /camera/image` and
# `graspflow topic echo /joint_states`; command it by publishing to /joint_commands.
name: sim-camera
bus:
  prefix: sim-camera
  zenoh:
    multicast_scouting: false
topics:
  /camera/image:
    backend: iceoryx2
nodes:
  - id: pepper
    program: pepper_sim
    params: {fps: 30, joint_rate_hz: 50, seed: 0}
    inputs:
      joint_commands: {topic: /joint_commands, external: true}
      scene: {topic: /sim/scene, external: true}
    outputs:
      image: {topic: /camera/image}
      joint_states: {topic: /joint_states}
      grasp_result: {topic: /grasp_result}
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.5}
