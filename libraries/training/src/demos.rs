//! Demonstrations as an MCAP recording, the form a session on the real robot records too:
//!
//! - `/demonstration` (`trajectory_msgs/msg/JointTrajectory`): one per demonstrated grasp, the
//!   demonstrated arm's six joints (five and the hand), its initial state then its final state.
//! - `/camera/image` (`sensor_msgs/msg/Image`, `rgb8`): the views of the cube of the latest
//!   demonstration, each with
//! - `/joint_states` (`sensor_msgs/msg/JointState`: `HeadYaw`, `HeadPitch`) at the same stamp.
//!
//! Beside the recording, `<name>.manifest.json` lists the demonstrations (arm, images, stamp).
//! Reading pairs each image with the head state of its stamp and the demonstration before it,
//! and runs the detector on it: (Cx, Cy) always come from the image.

use crate::folder::{write_json, JsonError};
use crate::views::{SampleMaker, Shown, View};
use graspflow_learn::dataset::Sample;
use graspflow_learn::trajectory::Point;
use graspflow_recording::{
    check_schema, OpenError, Recording, RecordingWriter, SchemaError, WriteError, DEFAULT_FLUSH_EVERY,
};
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use graspflow_schemas::{type_info, DecodeError, EncodeError, Message};
use graspflow_vision::{DetectError, ImageView};
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

pub const DEMONSTRATION_TOPIC: &str = "/demonstration";
pub const IMAGE_TOPIC: &str = "/camera/image";
pub const HEAD_TOPIC: &str = "/joint_states";
/// Time between two recorded views.
const VIEW_PERIOD_NANOS: u64 = 100_000_000;

/// Writing a demonstrations recording failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("{}: {cause}", path.display())]
    Encode { path: PathBuf, cause: EncodeError },
    #[error("{type_name} is not a type graspflow knows")]
    UnknownType { type_name: &'static str },
    #[error(transparent)]
    Manifest(#[from] JsonError),
}

/// Reading a demonstrations recording failed; `at` names the file, topic and stamp.
#[derive(Debug, thiserror::Error)]
pub enum DemosError {
    #[error(transparent)]
    Open(#[from] OpenError),
    #[error("{}: {cause}", path.display())]
    Schema { path: PathBuf, cause: Box<SchemaError> },
    #[error("{at}: {cause}")]
    Decode { at: String, cause: DecodeError },
    #[error("{at}: joint names {names:?} are not one arm's six joints in order")]
    JointNames { at: String, names: Vec<String> },
    #[error("{at}: a demonstration has 2 points (initial, final), this one {points}")]
    Points { at: String, points: usize },
    #[error("{at}: point {point} needs 6 positions, has {positions}")]
    Positions { at: String, point: usize, positions: usize },
    #[error("{at}: no HeadYaw and HeadPitch positions")]
    NoHead { at: String },
    #[error("{at}: an image before any {DEMONSTRATION_TOPIC}")]
    ImageFirst { at: String },
    #[error("{at}: no {HEAD_TOPIC} head state with this image's stamp")]
    NoHeadState { at: String },
    #[error(
        "{at}: graspflow reads rgb8 images of width x height x 3 bytes; this one is {encoding} with {bytes} bytes for {width}x{height}"
    )]
    NotRgb8 { at: String, encoding: String, bytes: usize, width: usize, height: usize },
    #[error("{at}: {cause}")]
    Detect { at: String, cause: DetectError },
    #[error(
        "{}: no {DEMONSTRATION_TOPIC} messages: not a demonstrations recording (`graspflow collect` writes one)",
        path.display()
    )]
    NotDemonstrations { path: PathBuf },
}

#[derive(Debug, Serialize)]
struct ManifestEntry {
    arm: Arm,
    images: usize,
    stamp_nanos: u64,
}

#[derive(Debug, Serialize)]
struct Manifest {
    recording: String,
    source: String,
    seed: u64,
    images: usize,
    topics: BTreeMap<&'static str, &'static str>,
    demonstrations: Vec<ManifestEntry>,
}

/// Writes a collection as it is made.
pub struct DemoWriter {
    path: PathBuf,
    writer: RecordingWriter,
    stamp_nanos: u64,
    sequence: u64,
    last_position: Option<usize>,
    manifest: Manifest,
}

impl std::fmt::Debug for DemoWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DemoWriter").field("path", &self.path).finish_non_exhaustive()
    }
}

fn topics() -> BTreeMap<&'static str, &'static str> {
    BTreeMap::from([
        (DEMONSTRATION_TOPIC, JointTrajectory::TYPE_NAME),
        (IMAGE_TOPIC, Image::TYPE_NAME),
        (HEAD_TOPIC, JointState::TYPE_NAME),
    ])
}

pub fn manifest_path(recording: &Path) -> PathBuf {
    recording.with_extension("manifest.json")
}

impl DemoWriter {
    pub fn create(path: &Path, images: usize, seed: u64) -> Result<Self, RecordError> {
        let source = "pepper_sim scripted demonstrator".to_string();
        let metadata = BTreeMap::from([
            ("content".to_string(), "graspflow demonstrations".to_string()),
            ("source".to_string(), source.clone()),
            ("seed".to_string(), seed.to_string()),
        ]);
        let writer = RecordingWriter::create(path, &metadata, DEFAULT_FLUSH_EVERY)?;
        let recording = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let manifest =
            Manifest { recording, source, seed, images, topics: topics(), demonstrations: Vec::new() };
        let stamp_nanos = graspflow_recording::now_nanos();
        Ok(Self { path: path.to_path_buf(), writer, stamp_nanos, sequence: 0, last_position: None, manifest })
    }

    fn write<T: Message>(&mut self, topic: &str, message: &T) -> Result<(), RecordError> {
        let info = type_info(T::TYPE_NAME).ok_or(RecordError::UnknownType { type_name: T::TYPE_NAME })?;
        self.sequence += 1;
        let data =
            message.encode().map_err(|cause| RecordError::Encode { path: self.path.clone(), cause })?;
        self.writer.write(topic, info, self.sequence, self.stamp_nanos, &data)?;
        Ok(())
    }

    pub fn write_view(&mut self, view: &View) -> Result<(), RecordError> {
        let header = Header::new(Time::from_nanos(self.stamp_nanos), "torso");
        if self.last_position != Some(view.shown.position) {
            self.last_position = Some(view.shown.position);
            self.write_demonstration(view, header.clone())?;
        }
        if let Some(entry) = self.manifest.demonstrations.last_mut() {
            entry.images += 1;
        }
        self.write(HEAD_TOPIC, &head_state(header.clone(), view))?;
        let mut image = Image::rgb8(
            Header::new(header.stamp, "CameraBottom_optical_frame"),
            view.image.width as u32,
            view.image.height as u32,
        );
        image.data.clear();
        image.data.extend_from_slice(view.image.rgb);
        self.write(IMAGE_TOPIC, &image)?;
        self.stamp_nanos += VIEW_PERIOD_NANOS;
        Ok(())
    }

    /// The first view of a demonstration: the demonstration itself, and its manifest entry.
    fn write_demonstration(&mut self, view: &View, header: Header) -> Result<(), RecordError> {
        let demo = &view.shown;
        self.write(
            DEMONSTRATION_TOPIC,
            &demonstration_message(header, demo.arm, &demo.initial, &demo.final_angles),
        )?;
        let entry = ManifestEntry { arm: demo.arm, images: 0, stamp_nanos: self.stamp_nanos };
        self.manifest.demonstrations.push(entry);
        Ok(())
    }

    /// Closes the recording, writes the manifest.
    pub fn finish(self) -> Result<Written, RecordError> {
        let messages = self.writer.finish()?;
        let manifest = manifest_path(&self.path);
        write_json(&manifest, &self.manifest)?;
        Ok(Written {
            demonstrations: self.manifest.demonstrations.len(),
            images: self.manifest.images,
            messages,
            path: self.path,
            manifest,
        })
    }
}

/// What a [`DemoWriter`] wrote; its `Display` is the line to tell the user.
#[derive(Debug)]
pub struct Written {
    pub demonstrations: usize,
    pub images: usize,
    pub messages: u64,
    pub path: PathBuf,
    pub manifest: PathBuf,
}

impl std::fmt::Display for Written {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} demonstrations, {} images ({} messages) written to {}; manifest {}",
            self.demonstrations,
            self.images,
            self.messages,
            self.path.display(),
            self.manifest.display()
        )
    }
}

fn head_state(header: Header, view: &View) -> JointState {
    JointState {
        header,
        name: vec!["HeadYaw".into(), "HeadPitch".into()],
        position: vec![view.shown.head_yaw_rad, view.shown.head_pitch_rad],
        ..JointState::default()
    }
}

fn demonstration_message(header: Header, arm: Arm, initial: &Point, final_angles: &Point) -> JointTrajectory {
    let point = |positions: &Point, secs: f64| JointTrajectoryPoint {
        positions: positions.to_vec(),
        time_from_start: Duration::from_secs_f64(secs),
        ..JointTrajectoryPoint::default()
    };
    JointTrajectory {
        header,
        joint_names: arm.joint_names().map(String::from).to_vec(),
        points: vec![point(initial, 0.0), point(final_angles, 1.0)],
    }
}

/// A demonstration read back: its index in the recording, arm and states.
#[derive(Clone, Debug)]
struct Demo {
    index: usize,
    arm: Arm,
    initial: Point,
    final_angles: Point,
}

fn demo_from(message: &JointTrajectory, index: usize, at: &str) -> Result<Demo, DemosError> {
    let arm = message.joint_names.first().and_then(|name| Arm::of_joint(name));
    let Some(arm) = arm.filter(|arm| message.joint_names == arm.joint_names().map(String::from).to_vec())
    else {
        return Err(DemosError::JointNames { at: at.into(), names: message.joint_names.clone() });
    };
    let state = |k: usize| -> Result<Point, DemosError> {
        let positions = message.points.get(k).map(|p| p.positions.as_slice()).unwrap_or_default();
        positions.try_into().map_err(|_| DemosError::Positions {
            at: at.into(),
            point: k,
            positions: positions.len(),
        })
    };
    if message.points.len() != 2 {
        return Err(DemosError::Points { at: at.into(), points: message.points.len() });
    }
    Ok(Demo { index, arm, initial: state(0)?, final_angles: state(1)? })
}

fn head_from(message: &JointState, at: &str) -> Result<(f64, f64), DemosError> {
    match (message.position_of("HeadYaw"), message.position_of("HeadPitch")) {
        (Some(yaw), Some(pitch)) => Ok((yaw, pitch)),
        _ => Err(DemosError::NoHead { at: at.into() }),
    }
}

/// The samples of a demonstrations recording, and the images without a detection.
pub fn read_demos(path: &Path) -> Result<(Vec<Sample>, usize), DemosError> {
    let recording = Recording::open(path)?;
    for damage in &recording.damage {
        eprintln!("warning: {}: {damage}", path.display());
    }
    let topic_of = topics_of(&recording, path)?;
    let mut reader = Reader { demo: None, demos: 0, heads: HashMap::new(), maker: SampleMaker::new() };
    for message in &recording.messages {
        let Some(&(topic, type_name)) = topic_of.get(&message.channel_id) else { continue };
        let stamp = message.publish_time_nanos;
        let at = format!("{}: {topic} at {stamp} ns", path.display());
        reader.read(topic, type_name, stamp, &message.data, &at)?;
    }
    if reader.demos == 0 {
        return Err(DemosError::NotDemonstrations { path: path.to_path_buf() });
    }
    Ok((reader.maker.samples, reader.maker.missed))
}

/// Each channel's topic and type, every schema checked against the current types.
fn topics_of<'a>(
    recording: &'a Recording,
    path: &Path,
) -> Result<HashMap<u16, (&'a str, &'static str)>, DemosError> {
    let mut topic_of = HashMap::new();
    for channel in recording.channels.values() {
        let info = check_schema(channel)
            .map_err(|cause| DemosError::Schema { path: path.to_path_buf(), cause: Box::new(cause) })?;
        topic_of.insert(channel.id, (channel.topic.as_str(), info.name));
    }
    Ok(topic_of)
}

/// What the messages read so far say: the latest demonstration, the head state at each stamp,
/// and the samples made.
struct Reader {
    demo: Option<Demo>,
    demos: usize,
    heads: HashMap<u64, (f64, f64)>,
    maker: SampleMaker,
}

impl Reader {
    fn read(
        &mut self,
        topic: &str,
        type_name: &str,
        stamp: u64,
        data: &[u8],
        at: &str,
    ) -> Result<(), DemosError> {
        let undecodable = |cause: DecodeError| DemosError::Decode { at: at.into(), cause };
        match (topic, type_name) {
            (DEMONSTRATION_TOPIC, JointTrajectory::TYPE_NAME) => {
                let message = JointTrajectory::decode(data).map_err(undecodable)?;
                self.demo = Some(demo_from(&message, self.demos, at)?);
                self.demos += 1;
            }
            (HEAD_TOPIC, JointState::TYPE_NAME) => {
                let state = JointState::decode(data).map_err(undecodable)?;
                self.heads.insert(stamp, head_from(&state, at)?);
            }
            (IMAGE_TOPIC, Image::TYPE_NAME) => {
                let image = Image::decode(data).map_err(undecodable)?;
                self.image(&image, stamp, at)?;
            }
            _ => {}
        }
        Ok(())
    }

    /// An image, paired with the demonstration before it and the head state of its stamp.
    fn image(&mut self, image: &Image, stamp: u64, at: &str) -> Result<(), DemosError> {
        let Some(demo) = &self.demo else { return Err(DemosError::ImageFirst { at: at.into() }) };
        let Some(&head) = self.heads.get(&stamp) else {
            return Err(DemosError::NoHeadState { at: at.into() });
        };
        add_image(&mut self.maker, demo, head, image, at)
    }
}

fn add_image(
    maker: &mut SampleMaker,
    demo: &Demo,
    (yaw, pitch): (f64, f64),
    image: &Image,
    at: &str,
) -> Result<(), DemosError> {
    let (width, height) = (image.width as usize, image.height as usize);
    if image.encoding != "rgb8" || image.data.len() != width * height * 3 {
        let (encoding, bytes) = (image.encoding.clone(), image.data.len());
        return Err(DemosError::NotRgb8 { at: at.into(), encoding, bytes, width, height });
    }
    let shown = Shown {
        position: demo.index,
        arm: demo.arm,
        head_yaw_rad: yaw,
        head_pitch_rad: pitch,
        initial: demo.initial,
        final_angles: demo.final_angles,
    };
    let image = ImageView { width, height, rgb: &image.data };
    maker.add(&shown, &image).map_err(|cause| DemosError::Detect { at: at.into(), cause })
}
