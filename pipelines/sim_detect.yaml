# Simulator -> camera -> red-marker detector. Frames travel over iceoryx2 shared memory, detections
# over zenoh: `graspflow topic echo /marker` shows (Cx, Cy) for every frame.
name: sim-detect
bus:
  prefix: sim-detect
  zenoh:
    multicast_scouting: false
topics:
  /sim/image:
    backend: iceoryx2
  /camera/image:
    backend: iceoryx2
nodes:
  - id: pepper
    program: pepper_sim
    params: {fps: 30, seed: 0, cube_x_m: 0.25, cube_y_m: 0.075, head_yaw_rad: 0.0, head_pitch_rad: 0.2}
    inputs:
      joint_commands: {topic: /joint_commands, external: true}
      scene: {topic: /sim/scene, external: true}
    outputs:
      image: {topic: /sim/image}
      joint_states: {topic: /joint_states}
      grasp_result: {topic: /grasp_result}
  - id: camera
    program: camera
    params: {source: sim}
    inputs:
      input: {topic: /sim/image, queue: keep_latest}
    outputs:
      image: {topic: /camera/image}
  - id: detector
    program: marker_detector
    inputs:
      image: {topic: /camera/image, queue: keep_latest}
    outputs:
      detection: {topic: /marker}
