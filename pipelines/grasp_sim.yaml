# The paper's online graph (Fig. 4) against the simulated Pepper: camera -> red-marker detection
# -> gaze (the head finds the mark and holds it in view) -> arm selection (SVM) -> trajectory generation
# (GRU) -> safe execution and grasp, with the `trials` node setting the simulated world up
# (`/sim/scene`, read by the simulator alone), asking for a grasp (`/grasp_request`: "grasp now")
# and ending the run with a report. Frames travel over iceoryx2 shared memory, everything else
# over zenoh.
#
#   graspflow run pipelines/grasp_sim.yaml [--json] [--set trials.count=100 --set trials.seed=7]
#     [--set trials.placement=grid|extrapolate] [--set trials.table_height_offset_m=0.01]
#   graspflow topic echo /gaze/status     (from another terminal)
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
  # An e-stop holds for an executor that starts (or restarts) after it was published.
  /estop:
    latched: true
# Every node but the trials driver is restarted when it fails (a crash, a SIGKILL): the others
# keep running, and a restarted node takes up the graph where it is (`graspflow run` counts the
# restarts in its summary and report).
# The robot-side nodes (and the simulated robot, which stands for Pepper's own controllers) run
# under SCHED_FIFO, so other work on the machine cannot delay a frame, a trajectory or a set-point:
# the executor's control loop first (80), the robot's joint states next (75), the camera-to-
# trajectory chain (70). Where the machine does not allow it (no CAP_SYS_NICE, no rtprio limit)
# each warns and runs without (`if_denied: warn`); benches/README.md, "Under load", measures both.
# Memory is not locked here (`lock_memory: true`, as grasp_pepper.yaml's executor has): with
# mlockall every thread's allocator arena is made resident, about 0.7 GB a node process.
nodes:
  - id: pepper
    program: pepper_sim
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 75, if_denied: warn}
    params: {fps: 30, seed: 0}
    inputs:
      joint_commands: {topic: /joint_commands}
      head_commands: {topic: /head_commands}
      scene: {topic: /sim/scene}
    outputs:
      image: {topic: /sim/image}
      joint_states: {topic: /joint_states}
      grasp_result: {topic: /grasp_result}
      scene_markers: {topic: /sim/markers}
  - id: camera
    program: camera
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    params: {source: sim}
    inputs:
      input: {topic: /sim/image, queue: keep_latest}
    outputs:
      image: {topic: /camera/image}
      camera_info: {topic: /camera/camera_info}
  - id: detector
    program: marker_detector
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    inputs:
      image: {topic: /camera/image, queue: keep_latest}
    outputs:
      detection: {topic: /marker}
  - id: gaze
    program: gaze
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    inputs:
      request: {topic: /grasp_request}
      detection: {topic: /marker}
      joint_states: {topic: /joint_states}
    outputs:
      head_commands: {topic: /head_commands}
      ready: {topic: /gaze/ready}
      status: {topic: /gaze/status}
  - id: selector
    program: arm_selector
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    inputs:
      detection: {topic: /gaze/ready}
      joint_states: {topic: /joint_states}
    outputs:
      choice: {topic: /arm_choice}
  - id: generator
    program: trajectory_generator
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    params: {duration_secs: 2.5}
    inputs:
      choice: {topic: /arm_choice, queue: keep_latest}
      joint_states: {topic: /joint_states}
    outputs:
      trajectory: {topic: /trajectory}
      timing: {topic: /trajectory/timing}
  - id: executor
    program: executor
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 80, if_denied: warn}
    # The simulated table (what a user would measure on a real one): the executor refuses any
    # plan that brings a link of the arm within table_margin_m of it.
    params:
      close_hand_to: 0.02
      settle_secs: 0.0
      table_top_z_m: 0.010
      table_x_m: [0.12, 0.70]
      table_y_m: [-0.50, 0.50]
      table_margin_m: 0.003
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
    params: {count: 20, seed: 0, placement: random, start_noise_rad: 0.2}
    on_exit: shutdown
    # Started once every other node of its host said it is ready (model loaded, ports open).
    start: after-ready
    inputs:
      grasp_result: {topic: /grasp_result}
      status: {topic: /execution/status}
      timing: {topic: /trajectory/timing}
      gaze: {topic: /gaze/status}
      # How long "grasp now" takes to move the arm, and whether the mark was in view then.
      detection: {topic: /marker, queue: keep_latest}
      joint_commands: {topic: /joint_commands}
    outputs:
      scene: {topic: /sim/scene}
      grasp_request: {topic: /grasp_request}
  # What viewers draw (Foxglove with --view, `graspflow mcap render`); nothing robot-side reads it.
  - id: robot_state
    program: robot_state_publisher
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    inputs:
      joint_states: {topic: /joint_states}
    outputs:
      tf: {topic: /tf}
      tf_static: {topic: /tf_static}
      robot_description: {topic: /robot_description}
  - id: markers
    program: grasp_markers
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    inputs:
      detection: {topic: /marker}
      trajectory: {topic: /trajectory}
    outputs:
      annotations: {topic: /camera/annotations}
      hand_path: {topic: /trajectory/hand_path}
