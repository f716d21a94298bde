# The robot side of grasp_pepper.yaml, with its NAOqi backends, against SoftBank's qiBullet:
# Bullet physics with SoftBank's own Pepper model and meshes, run by the `qibullet` node behind
# the NAOqi sidecar's protocol (the socket /tmp/graspflow-qibullet/sidecar.sock). The camera is
# Pepper's bottom (mouth) camera at 320x240 as ALVideoDevice gives it, remapped through its own
# calibration to the camera the model was trained with. Bullet judges each grasp: the executor
# closes the hand and lifts; the cube must rise 20 mm above the table and stay in the hand 1 s.
#
#   bash libraries/qibullet/setup.sh --accept-softbank-licence   (once: qibullet, pybullet, meshes)
#   graspflow run pipelines/grasp_qibullet.yaml --set trials.count=100 --json
#
# Run it from the checkout: its model, models/pepper-qibullet, is named relative to the working folder.
name: grasp-qibullet
bus:
  prefix: grasp-qibullet
  zenoh:
    multicast_scouting: false
topics:
  /camera/image:
    backend: iceoryx2
  /estop:
    latched: true
# No `sched:` here (grasp_sim.yaml and grasp_pepper.yaml have it): Bullet steps the physics in the
# world's process, which real-time robot nodes would preempt on a small machine.
nodes:
  # The world: what stands in for the robot and the room; the run ends with it. /world/cube_pose
  # is ground truth for readers of a recording; no robot-side node reads it.
  - id: world
    program: qibullet
    on_exit: shutdown
    params: {seed: 0, pose_rate_hz: 30}
    inputs:
      scene: {topic: /sim/scene}
    outputs:
      grasp_result: {topic: /grasp_result}
      cube_pose: {topic: /world/cube_pose}
  - id: trials
    program: trials
    # Starts within 0.1 rad of the demonstrated one: at 0.2 the left ElbowRoll (-1.386) could leave
    # its limit (-1.562), which qiBullet refuses.
    params: {count: 20, seed: 0, placement: random, start_noise_rad: 0.1, trial_timeout_secs: 40, startup_timeout_secs: 120}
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
  # The robot side, as on a real Pepper (grasp_pepper.yaml), its sidecar the world's. The nodes
  # that use the sidecar start before qiBullet listens; they fail to connect and are restarted
  # until it does (a few seconds).
  - id: robot
    program: naoqi_joint_states
    restart: {policy: on-failure, max_restarts: 20, backoff_secs: 0.5}
    params: {rate_hz: 50, naoqi_sidecar: /tmp/graspflow-qibullet/sidecar.sock}
    outputs:
      joint_states: {topic: /joint_states}
  - id: camera
    program: camera
    restart: {policy: on-failure, max_restarts: 20, backoff_secs: 0.5}
    params: {source: naoqi, naoqi_sidecar: /tmp/graspflow-qibullet/sidecar.sock, fps: 5, reference: pepper_bottom}
    outputs:
      image: {topic: /camera/image}
      camera_info: {topic: /camera/camera_info}
  - id: detector
    program: marker_detector
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    inputs:
      image: {topic: /camera/image, queue: keep_latest}
    outputs:
      detection: {topic: /marker}
  - id: gaze
    program: gaze
    restart: {policy: on-failure, max_restarts: 20, backoff_secs: 0.5}
    params: {backend: naoqi, naoqi_sidecar: /tmp/graspflow-qibullet/sidecar.sock}
    inputs:
      request: {topic: /grasp_request}
      detection: {topic: /marker}
      joint_states: {topic: /joint_states}
    outputs:
      head_commands: {topic: /head_commands}
      ready: {topic: /gaze/ready}
      status: {topic: /gaze/status}
  # The model learned from demonstrations of the grasp Bullet's Pepper holds
  # (graspflow train --demonstrator qibullet --out models/pepper-qibullet).
  - id: selector
    program: arm_selector
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    params: {model: models/pepper-qibullet}
    inputs:
      detection: {topic: /gaze/ready}
      joint_states: {topic: /joint_states}
    outputs:
      choice: {topic: /arm_choice}
  - id: generator
    program: trajectory_generator
    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}
    params: {model: models/pepper-qibullet, duration_secs: 3.0}
    inputs:
      choice: {topic: /arm_choice, queue: keep_latest}
      joint_states: {topic: /joint_states}
    outputs:
      trajectory: {topic: /trajectory}
      timing: {topic: /trajectory/timing}
  - id: executor
    program: executor
    restart: {policy: on-failure, max_restarts: 20, backoff_secs: 0.5}
    params:
      backend: naoqi
      naoqi_sidecar: /tmp/graspflow-qibullet/sidecar.sock
      # qiBullet renders a camera frame in about 0.1 s, during which its sidecar answers nothing:
      # joint states may be that late.
      watchdog_secs: 0.5
      settle_secs: 0.0
      close_hand_to: 0.02
      # The grasp of libraries/qibullet/FINDINGS.md: close over 0.6 s, let the fingers settle on the
      # cube 0.3 s, then pitch the shoulder up 0.15 rad over 1 s (the cube rises about 40 mm).
      close_secs: 0.6
      grip_secs: 0.3
      lift_rad: 0.15
      lift_secs: 1.0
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
