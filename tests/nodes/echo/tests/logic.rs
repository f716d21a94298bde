//! The echo node's logic, without any transport.

use graspflow_echo::{paired_ports, reencode, EchoError};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{NodeSpec, PortSpec};
use graspflow_transport::Backend;

fn port(msg_type: &str) -> PortSpec {
    PortSpec::new("/t", msg_type, Backend::Zenoh)
}

#[test]
fn reencoding_preserves_the_bytes() {
    let bytes = Header::new(Time { sec: 5, nanosec: 6 }, "f").encode().expect("encode");
    assert_eq!(reencode(Header::TYPE_NAME, &bytes).expect("reencode"), bytes);
    assert!(matches!(reencode(Header::TYPE_NAME, &[0, 1, 0, 0, 1]), Err(EchoError::Decode(_))));
    assert!(matches!(reencode("nope/msg/Nope", &bytes), Err(EchoError::UnknownType(_))));
}

#[test]
fn inputs_must_pair_with_outputs_of_the_same_type() {
    let mut spec = NodeSpec { id: "e".into(), ..Default::default() };
    spec.inputs.insert("a".into(), port(Header::TYPE_NAME));
    assert!(matches!(paired_ports(&spec), Err(EchoError::Unpaired { .. })));
    spec.outputs.insert("a".into(), port("sensor_msgs/msg/Image"));
    let err = paired_ports(&spec).expect_err("types differ");
    assert!(err.to_string().contains("sensor_msgs/msg/Image"), "{err}");
    spec.outputs.insert("a".into(), port(Header::TYPE_NAME));
    assert_eq!(paired_ports(&spec).expect("paired"), [("a".to_string(), Header::TYPE_NAME.to_string())]);
}
