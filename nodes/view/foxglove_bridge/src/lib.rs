//! **`foxglove_bridge`**: the running graph, live, in Foxglove (as ROS 2's `foxglove_bridge`).
//! It serves the Foxglove WebSocket protocol through the Foxglove SDK and advertises one channel
//! per input topic, with the topic's `ros2msg` schema, relaying every sample unchanged as `cdr`
//! to each client subscribed to it. `graspflow run FILE --view [ADDR]` adds one to any graph,
//! subscribed to every topic; a pipeline can also declare it.
//!
//! - Subscribes to every input it is given (any type, either backend); publishes nothing.
//! - A slow or stalled client never slows the graph: each client has its own queue of
//!   `backlog` messages, and when it is full that client's oldest messages are dropped.
//! - Latched topics: the last message of each topic in `latched` is kept and sent to a client
//!   the moment it subscribes (the robot description and the static transforms, which are
//!   published rarely).
//!
//! Parameters (defaults): `address` (`127.0.0.1:8765`, Foxglove's usual; port 0 picks a free
//! one, logged), `latched` (`[/robot_description, /tf_static, /camera/camera_info]`), `backlog`
//! (128 messages per client), `name` (the graph's node id).

pub mod bridge;
pub mod node;

pub use bridge::{parse_address, AddressError, Bridge, BridgeConfig, BridgeError};
pub use node::{run, PROGRAM};
