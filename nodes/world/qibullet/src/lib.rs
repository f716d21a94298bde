//! **`qibullet`**: SoftBank's qiBullet as the world behind the robot side: Bullet physics with
//! SoftBank's own Pepper model and meshes (PyPI `qibullet` 1.4.6 on `pybullet` 3.2.7), run as a
//! child process (`libraries/qibullet/graspflow_qibullet.py`) under the Python that
//! `bash libraries/qibullet/setup.sh --accept-softbank-licence` prepares. The robot-side nodes
//! reach it exactly as they reach a real Pepper: through the NAOqi sidecar's protocol on the unix
//! socket `sidecar` (measured angles, head set-points, timed arm plans, the hand, and the bottom
//! camera's 320x240 frames and calibration as `ALVideoDevice` gives them). This node speaks to
//! the world socket only: it sets each trial up, publishes the cube's true pose, and passes on
//! Bullet's verdict.
//!
//! | port | direction | type | what |
//! |---|---|---|---|
//! | `scene` | in | `graspflow_msgs/msg/SimScene` | start a trial: cube, table, arm starts (world only) |
//! | `grasp_result` | out | `graspflow_msgs/msg/GraspResult` | Bullet's verdict of each trial |
//! | `cube_pose` | out | `geometry_msgs/msg/PoseStamped` | the cube's true pose, torso frame, at `pose_rate_hz` (world only, like `/sim/*`) |
//!
//! The verdict is Bullet's: after the hand closes, the executor lifts the arm; the grasp succeeds
//! when the cube is at least 20 mm above the table and stays in the hand for 1 s. Failures:
//! `missed`, `dropped`, `knocked` (the cube moved more than 10 mm before the hand closed),
//! `collision` (a Bullet contact between an arm link and the table, naming the link), `timeout`.
//!
//! Parameters (defaults): `python` (`$GRASPFLOW_QIBULLET_VENV/bin/python`, else
//! `~/.cache/graspflow/qibullet-venv/bin/python`), `script` (the shipped world program),
//! `sidecar` (`/tmp/graspflow-qibullet/sidecar.sock`), `world_socket`
//! (`/tmp/graspflow-qibullet/world.sock`), `seed` (0), `pose_rate_hz` (30), `startup_secs` (60),
//! `urdf` (the committed Pepper, for the demonstrated start states), `demonstrator` (`qibullet`: the
//! scripted person whose start states the trials begin near; `pepper_sim` for our simulator's).

mod node;
pub mod trial;
pub mod world;

pub use node::{run, PROGRAM};
pub use world::{WorldClient, WorldLaunch, WorldProcess, WorldRequestError, WorldStartError, SETUP_COMMAND};
