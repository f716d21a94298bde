# The same graph on a real Pepper: the simulator is replaced by a camera and the NAOqi bridge.
#
#   1. On the machine that runs this graph, as its user (the sidecar's unix socket,
#      /tmp/graspflow-naoqi/sidecar.sock, is that user's alone), with `pip install qi`:
#        python3 libraries/naoqi/naoqi/graspflow_naoqi.py --naoqi tcp://<pepper-ip>:9559 --wake-up
#   2. graspflow run pipelines/grasp_pepper.yaml        (built with --features opencv for the camera)
#   3. Put the cube down anywhere on the marked band, then ask for one grasp (the head finds it):
#        graspflow topic pub /grasp_request graspflow_msgs/msg/GraspRequest '{}'
#      and watch the search with `graspflow topic echo /gaze/status`;
#      and stop any motion at once with:
#        graspflow topic pub /estop std_msgs/msg/Bool '{"data": true}'
#
# The camera here is a V4L2 device (`device: 0`); for Pepper's own bottom camera, stream it to the
# host as a video device or point `source: video` at a stream URL OpenCV can open.
name: grasp-pepper
bus:
  prefix: grasp-pepper
  zenoh:
    multicast_scouting: false
topics:
  /camera/image:
    backend: iceoryx2
  # An e-stop holds for an executor that starts (or restarts) after it was published.
  /estop:
    latched: true
# Every node but the trials driver is restarted when it fails (a crash, a SIGKILL): the others
# keep running, and a restarted node takes up the graph where it is (`graspflow run` counts the
# restarts in its summary and report).
# The robot-side nodes run under SCHED_FIFO (as in grasp_sim.yaml: the executor's control loop
# first, the joint states next, the camera-to-trajectory chain after), the executor with its memory
# locked; on a machine that does not allow it the executor's launch fails with the reason (give the
# launching user CAP_SYS_NICE and CAP_IPC_LOCK, or rtprio and memlock limits), the others warn.
nodes:
  - id: robot
    program: naoqi_joint_states
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 75, if_denied: warn}
    params: {rate_hz: 50}
    outputs:
      joint_states: {topic: /joint_states}
  - id: camera
    program: camera
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 70, if_denied: warn}
    params: {source: device, device: 0, fps: 30}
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
    params: {backend: naoqi}
    inputs:
      request: {topic: /grasp_request, external: true}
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
    params: {duration_secs: 3.0}
    inputs:
      choice: {topic: /arm_choice, queue: keep_latest}
      joint_states: {topic: /joint_states}
    outputs:
      trajectory: {topic: /trajectory}
      timing: {topic: /trajectory/timing}
  - id: executor
    program: executor
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    sched: {policy: fifo, priority: 80, lock_memory: true}
    # The table, measured by the user in Pepper's torso frame (x forward, y left, z up, metres;
    # the torso origin is 0.820 m above the floor with the legs straight): the top's height above
    # that origin (the top's height above the floor minus 0.820) and its extent. The executor
    # refuses any plan that brings a link of the arm within table_margin_m of it.
    params:
      backend: naoqi
      settle_secs: 0.0
      close_hand_to: 0.02
      table_top_z_m: 0.010
      table_x_m: [0.12, 0.70]
      table_y_m: [-0.50, 0.50]
      table_margin_m: 0.003
    inputs:
      trajectory: {topic: /trajectory, queue: keep_latest}
      joint_states: {topic: /joint_states}
      grasp_request: {topic: /grasp_request, external: true}
      estop: {topic: /estop, external: true}
    outputs:
      joint_commands: {topic: /joint_commands}
      status: {topic: /execution/status}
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
