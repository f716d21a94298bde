//! The `pepper_sim` node as its own process: frames arrive over iceoryx2, joint states over zenoh,
//! a trial's scene set and a demonstrated pose commanded, then the hand closed, ends in a
//! successful grasp verdict.

use graspflow_robot::Pepper;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::Point;
use graspflow_schemas::graspflow_msgs::{GraspResult, SimScene};
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{NodeSpec, PortSpec};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::Renderer;
use graspflow_sim::scene::marked_positions;
use graspflow_transport::{Backend, Bus, BusConfig, QueuePolicy, Subscriber, ZenohConfig, ZenohMode};
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(30);

fn bus(prefix: &str, listen: Vec<String>, connect: Vec<String>) -> BusConfig {
    let zenoh = ZenohConfig {
        mode: ZenohMode::Peer,
        listen,
        connect,
        multicast_scouting: false,
        ..ZenohConfig::default()
    };
    BusConfig { prefix: prefix.into(), zenoh, ..Default::default() }
}

fn port<T: Message>(topic: &str, backend: Backend) -> PortSpec {
    PortSpec::new(topic, T::TYPE_NAME, backend)
}

fn sim_spec(bus: BusConfig) -> NodeSpec {
    let mut spec = NodeSpec { id: "sim-under-test".into(), bus, ..Default::default() };
    spec.params.insert("seed".into(), serde_json::json!(3));
    spec.outputs.insert("image".into(), port::<Image>("/camera/image", Backend::Iceoryx2));
    spec.outputs.insert("joint_states".into(), port::<JointState>("/joint_states", Backend::Zenoh));
    spec.outputs.insert("grasp_result".into(), port::<GraspResult>("/grasp_result", Backend::Zenoh));
    spec.inputs.insert("joint_commands".into(), port::<JointState>("/joint_commands", Backend::Zenoh));
    spec.inputs.insert("scene".into(), port::<SimScene>("/sim/scene", Backend::Zenoh));
    spec
}

fn spawn(spec: &NodeSpec) -> Child {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-sim", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("spec.json");
    std::fs::write(&path, serde_json::to_vec(spec).expect("spec JSON")).expect("write spec");
    Command::new(GRASPFLOW)
        .args(["node", "pepper_sim", "--spec"])
        .arg(&path)
        .spawn()
        .expect("spawn pepper_sim")
}

fn first<T: Message>(subscriber: &mut Subscriber<T>, what: &str) -> T {
    let deadline = Instant::now() + DEADLINE;
    while Instant::now() < deadline {
        if let Some(message) = subscriber.recv_timeout(Duration::from_millis(100)).expect(what) {
            return message;
        }
    }
    panic!("no {what} within {DEADLINE:?}");
}

fn stop(mut child: Child) {
    kill(Pid::from_raw(child.id() as i32), Signal::SIGTERM).expect("SIGTERM");
    let deadline = Instant::now() + DEADLINE;
    while Instant::now() < deadline {
        if let Some(status) = child.try_wait().expect("wait") {
            assert!(status.success(), "pepper_sim exited with {status}");
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("pepper_sim did not stop after SIGTERM");
}

#[test]
fn a_commanded_demonstration_is_judged_a_successful_grasp() {
    let prefix = format!("gf-test-{}-sim", std::process::id());
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-sim", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let endpoint = format!("unixsock-stream/{}", dir.join("bus.sock").display());
    let bus_here = Bus::new("sim-test", bus(&prefix, vec![endpoint.clone()], vec![]));
    let spec = sim_spec(bus(&prefix, vec![], vec![endpoint]));
    let topic = |name: &str| spec.outputs.get(name).or(spec.inputs.get(name)).expect("port").topic_config();
    let mut images = bus_here.subscriber::<Image>(&topic("image"), QueuePolicy::KeepLatest).expect("sub");
    let mut states =
        bus_here.subscriber::<JointState>(&topic("joint_states"), QueuePolicy::KeepLatest).expect("sub");
    let mut results =
        bus_here.subscriber::<GraspResult>(&topic("grasp_result"), QueuePolicy::Queue(4)).expect("sub");
    let scenes = bus_here.publisher::<SimScene>(&topic("scene")).expect("pub");
    let commands = bus_here.publisher::<JointState>(&topic("joint_commands")).expect("pub");
    let child = spawn(&spec);

    let frame = first(&mut images, "camera frame");
    assert_eq!((frame.width, frame.height, frame.encoding.as_str()), (320, 240, "rgb8"));
    assert_eq!(first(&mut states, "joint state").name.len(), 14);

    let pepper = Pepper::load_default().expect("URDF");
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let placement = marked_positions()[9];
    let demo = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 3)
        .demonstrate(placement, 1)
        .expect("reachable");
    let cube = placement.cube_centre();
    let scene = SimScene {
        header: Header::new(Time::now(), "torso"),
        trial: 1,
        torso_from_cube: Point { x: cube.x, y: cube.y, z: cube.z },
        table_height_offset_m: 0.0,
        start_noise_rad: 0.0,
    };
    let pose = |hand: f64| {
        let mut position = demo.final_angles.to_vec();
        position[5] = hand;
        JointState {
            header: Header::new(Time::now(), "torso"),
            name: demo.arm.joint_names().map(String::from).to_vec(),
            position,
            ..Default::default()
        }
    };
    let deadline = Instant::now() + DEADLINE;
    let result = loop {
        assert!(Instant::now() < deadline, "no grasp result within {DEADLINE:?}");
        scenes.publish(&scene).expect("scene");
        std::thread::sleep(Duration::from_millis(200));
        commands.publish(&pose(0.9)).expect("reach, hand open");
        std::thread::sleep(Duration::from_millis(1500));
        commands.publish(&pose(0.02)).expect("close the hand");
        if let Some(result) = results.recv_timeout(Duration::from_secs(3)).expect("result") {
            break result;
        }
    };
    stop(child);
    assert_eq!(result.trial, 1);
    assert!(result.success, "{result:?}");
    assert!(result.lateral_error_mm <= 15.0 && result.tool_point == "naoqi_hand", "{result:?}");
    assert!(result.table_clearance_mm > 0.0 && result.failure.is_empty(), "{result:?}");
}
