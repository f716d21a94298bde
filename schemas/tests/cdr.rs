//! CDR encoding: ROS 2 byte layout, round trips, and garbage that must not panic.

use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::foxglove_msgs::{CircleAnnotation, ImageAnnotations, Point2};
use graspflow_schemas::geometry_msgs::Point;
use graspflow_schemas::geometry_msgs::{Transform, TransformStamped, Vector3};
use graspflow_schemas::graspflow_msgs::*;
use graspflow_schemas::sensor_msgs::CameraInfo;
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::std_msgs::StringMsg;
use graspflow_schemas::tf2_msgs::TFMessage;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use graspflow_schemas::visualization_msgs::{Marker, MARKER_LINE_STRIP};
use graspflow_schemas::{type_info, with_message_type, DecodeError, Message, ALL_TYPES};
use proptest::prelude::*;

fn header() -> Header {
    Header::new(Time { sec: 1_700_000_000, nanosec: 123_456_789 }, "CameraBottom_optical_frame")
}

fn round_trip<T: Message + PartialEq>(value: T) {
    let bytes = value.encode().expect("encode");
    assert_eq!(&bytes[..4], &[0, 1, 0, 0], "ROS 2 CDR little-endian header");
    assert_eq!(T::decode(&bytes).expect("decode"), value);
}

#[test]
fn header_bytes_match_ros2_layout() {
    let bytes = Header::new(Time { sec: 1, nanosec: 2 }, "ab").encode().expect("encode");
    let expected = [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0];
    assert_eq!(bytes, expected);
}

#[test]
fn joint_state_aligns_doubles_to_eight_bytes_after_the_encapsulation() {
    let state = JointState {
        header: Header::new(Time::default(), ""),
        name: vec!["a".into()],
        position: vec![1.5],
        ..Default::default()
    };
    let bytes = state.encode().expect("encode");
    let body = &bytes[4..];
    // header: 4 sec + 4 nanosec + 4 len + 1 NUL = 13; pad to 16 for the name count.
    assert_eq!(&body[16..20], &1u32.to_le_bytes());
    assert_eq!(&body[20..26], &[2, 0, 0, 0, b'a', 0]);
    // position count at 28 (aligned to 4), the double at 32 (aligned to 8).
    assert_eq!(&body[28..32], &1u32.to_le_bytes());
    assert_eq!(&body[32..40], &1.5f64.to_le_bytes());
    assert_eq!(JointState::decode(&bytes).expect("decode"), state);
}

#[test]
fn big_endian_payloads_decode_too() {
    let body = [0, 0, 0, 7, 0, 0, 0, 9, 0, 0, 0, 1, 0];
    let bytes: Vec<u8> = [0u8, 0, 0, 0].iter().chain(body.iter()).copied().collect();
    let decoded = Header::decode(&bytes).expect("decode");
    assert_eq!(decoded.stamp, Time { sec: 7, nanosec: 9 });
}

#[test]
fn every_type_round_trips() {
    let mut image = Image::rgb8(header(), 320, 240);
    image.data.iter_mut().enumerate().for_each(|(i, px)| *px = (i % 251) as u8);
    round_trip(image);
    round_trip(JointState {
        header: header(),
        name: vec!["HeadYaw".into(), "HeadPitch".into()],
        position: vec![0.1, -0.2],
        velocity: vec![0.0, 0.0],
        effort: vec![],
    });
    round_trip(JointTrajectory {
        header: header(),
        joint_names: vec!["LShoulderPitch".into()],
        points: (0..21)
            .map(|i| JointTrajectoryPoint {
                positions: vec![f64::from(i) * 0.01],
                time_from_start: Duration::from_secs_f64(f64::from(i) * 0.1),
                ..Default::default()
            })
            .collect(),
    });
    round_trip(MarkerDetection { header: header(), found: true, cx: 160.25, cy: 99.5, ..Default::default() });
    round_trip(ArmChoice { header: header(), arm: ARM_RIGHT, cx: 1.0, cy: 2.0, ..Default::default() });
    round_trip(GraspRequest { header: header(), trial: 3 });
    round_trip(SimScene {
        header: header(),
        trial: 3,
        torso_from_cube: Point { x: 0.2, y: 0.1, z: 0.01 },
        table_height_offset_m: -0.01,
        start_noise_rad: 0.2,
    });
    round_trip(GazeStatus {
        header: header(),
        trial: 3,
        state: GAZE_READY.into(),
        cx: 160.5,
        cy: 120.0,
        head_yaw: 0.1,
        head_pitch: 0.3,
        elapsed_secs: 1.25,
        reason: String::new(),
    });
    round_trip(GraspResult {
        header: header(),
        trial: 3,
        success: true,
        tool_point: "naoqi_hand".into(),
        ..Default::default()
    });
    round_trip(StringMsg { data: "<robot name=\"pepper\"/>".into() });
    round_trip(TFMessage {
        transforms: vec![TransformStamped {
            header: header(),
            child_frame_id: "Neck".into(),
            transform: Transform { translation: Vector3 { x: 0.0, y: 0.0, z: 0.17 }, ..Default::default() },
        }],
    });
    round_trip(Marker {
        header: header(),
        marker_type: MARKER_LINE_STRIP,
        points: vec![Point { x: 0.1, y: 0.2, z: 0.3 }; 3],
        ..Default::default()
    });
    let circle =
        CircleAnnotation { position: Point2 { x: 160.5, y: 99.0 }, diameter: 12.0, ..Default::default() };
    round_trip(ImageAnnotations { circles: vec![circle], ..Default::default() });
}

#[test]
fn camera_info_matrices_are_fixed_arrays_without_a_length() {
    let info = CameraInfo { header: header(), k: [1.0; 9], d: vec![0.5; 5], ..Default::default() };
    let bytes = info.encode().expect("encode");
    // header (4 + 4 + 4 + 27 chars + NUL = 40), height, width, "" (4 + 1), pad to 56, d: 4 + pad
    // + 5 doubles, then k, r and p as 30 doubles with no count, binnings and the ROI.
    let with_counts = 4 + 40 + 8 + 5 + 3 + 8 + 40 + 30 * 8 + 8 + 17;
    assert_eq!(bytes.len(), with_counts);
    assert_eq!(CameraInfo::decode(&bytes).expect("decode"), info);
}

#[test]
fn a_payload_of_another_type_is_an_error() {
    let image = Image::rgb8(header(), 4, 4).encode().expect("encode");
    assert!(matches!(Header::decode(&image), Err(DecodeError::Trailing { .. })));
    let header_bytes = header().encode().expect("encode");
    assert!(matches!(Image::decode(&header_bytes), Err(DecodeError::Cdr { .. })));
}

#[test]
fn short_and_foreign_encapsulations_are_errors() {
    assert!(matches!(Header::decode(&[0, 1]), Err(DecodeError::TooShort { len: 2, .. })));
    let err = Header::decode(&[0, 7, 0, 0, 0, 0]).expect_err("PL_CDR2 is not supported");
    assert!(err.to_string().contains("std_msgs/msg/Header"), "{err}");
}

#[test]
fn the_registry_and_the_dispatch_macro_agree() {
    for info in &ALL_TYPES {
        let hash = with_message_type!(info.name, T => T::type_hash(), unknown => 0);
        assert_eq!(hash, info.hash, "{}", info.name);
        assert!(info
            .definition
            .starts_with(with_message_type!(info.name, T => T::DEFINITION, unknown => "?")));
    }
    assert!(type_info("sensor_msgs/msg/Imag").is_none());
}

#[test]
fn definitions_name_their_dependencies_as_ros2msg_does() {
    let definition = JointTrajectory::DEFINITION;
    assert!(definition.contains("\nMSG: trajectory_msgs/JointTrajectoryPoint\n"));
    assert!(definition.contains("\nMSG: builtin_interfaces/Duration\n"));
    let json =
        (type_info(Header::TYPE_NAME).expect("known").decode_json)(&header().encode().expect("encode"))
            .expect("decode");
    assert_eq!(json["frame_id"], "CameraBottom_optical_frame");
}

fn decode_any(bytes: &[u8]) {
    for info in &ALL_TYPES {
        let _ = (info.decode_json)(bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn garbage_never_panics(mut bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
        decode_any(&bytes);
        if bytes.len() >= 2 {
            bytes[0] = 0;
            bytes[1] = 1;
        }
        decode_any(&bytes);
    }

    #[test]
    fn mutated_and_truncated_messages_never_panic(
        index in any::<prop::sample::Index>(),
        value in any::<u8>(),
        cut in any::<prop::sample::Index>(),
    ) {
        let state = JointState {
            header: header(),
            name: vec!["LElbowRoll".into(); 3],
            position: vec![0.5; 3],
            velocity: vec![0.1; 3],
            effort: vec![],
        };
        let mut bytes = state.encode().expect("encode");
        let at = index.index(bytes.len());
        bytes[at] = value;
        decode_any(&bytes);
        bytes.truncate(cut.index(bytes.len()));
        decode_any(&bytes);
    }
}

#[test]
fn encoding_into_a_buffer_matches_encode() {
    let mut image = Image::rgb8(header(), 32, 24);
    image.data[5] = 9;
    let bytes = image.encode().expect("encode");
    assert_eq!(image.encoded_len().expect("length"), bytes.len());
    let mut out = vec![0xee; bytes.len()];
    image.encode_to(&mut out.as_mut_slice()).expect("encode into");
    assert_eq!(out, bytes);
    assert!(image.encode_to(&mut &mut out[..10]).is_err(), "too small a buffer is an error");
}
