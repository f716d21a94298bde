# The paper's online graph (Fig. 4) against the simulated Pepper: camera -> red-marker detection
# -> arm selection (SVM) -> trajectory generation (GRU) -> safe execution, with the `trials` node
# placing the cube at random and ending the run with a report. Frames travel over iceoryx2 shared
# memory, everything else over zenoh.
#
#   graspflow run pipelines/grasp_sim.yaml [--json] [--set trials.count=100 --set trials.seed=7]
#   graspflow topic echo /trajectory     (from another terminal)
name: grasp-sim
bus:
  prefix: grasp-sim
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
    params: {fps: 30, seed: 0}
    inputs:
      joint_commands: {topic: /joint_commands}
      grasp_request: {topic: /grasp_request}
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
  - id: selector
    program: arm_selector
    inputs:
      detection: {topic: /marker, queue: keep_latest}
      joint_states: {topic: /joint_states}
    outputs:
      choice: {topic: /arm_choice}
  - id: generator
    program: trajectory_generator
    params: {duration_secs: 2.5}
    inputs:
      choice: {topic: /arm_choice, queue: keep_latest}
      joint_states: {topic: /joint_states}
    outputs:
      trajectory: {topic: /trajectory}
      timing: {topic: /trajectory/timing}
  - id: executor
    program: executor
    inputs:
      trajectory: {topic: /trajectory, queue: keep_latest}
      joint_states: {topic: /joint_states}
      grasp_request: {topic: /grasp_request}
      estop: {topic: /estop, external: true}
    outputs:
      joint_commands: {topic: /joint_commands}
      status: {topic: /execution/status}
  - id: trials
    program: trials
    params: {count: 20, seed: 0, placement: random}
    on_exit: shutdown
    inputs:
      grasp_result: {topic: /grasp_result}
      status: {topic: /execution/status}
      timing: {topic: /trajectory/timing}
    outputs:
      grasp_request: {topic: /grasp_request}
