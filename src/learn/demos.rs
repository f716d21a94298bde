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

use super::collect::{SampleMaker, Shown, View};
use anyhow::{bail, Context as _, Result};
use graspflow_detector::ImageView;
use graspflow_learn::dataset::Sample;
use graspflow_learn::trajectory::Point;
use graspflow_recording::{check_schema, Recording, RecordingWriter, DEFAULT_FLUSH_EVERY};
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use graspflow_schemas::{type_info, Message};
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

pub const DEMONSTRATION_TOPIC: &str = "/demonstration";
pub const IMAGE_TOPIC: &str = "/camera/image";
pub const HEAD_TOPIC: &str = "/joint_states";
/// Time between two recorded views.
const VIEW_PERIOD_NANOS: u64 = 100_000_000;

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
    pub fn create(path: &Path, images: usize, seed: u64) -> Result<Self> {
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

    fn write<T: Message>(&mut self, topic: &str, message: &T) -> Result<()> {
        let info = type_info(T::TYPE_NAME).context("a type graspflow knows")?;
        self.sequence += 1;
        self.writer.write(topic, info, self.sequence, self.stamp_nanos, &message.encode()?)?;
        Ok(())
    }

    pub fn write_view(&mut self, view: &View) -> Result<()> {
        let header = Header::new(Time::from_nanos(self.stamp_nanos), "torso");
        if self.last_position != Some(view.position) {
            self.last_position = Some(view.position);
            let demo = view.demonstration;
            self.write(
                DEMONSTRATION_TOPIC,
                &demonstration_message(header.clone(), demo.arm, &demo.initial, &demo.final_angles),
            )?;
            let entry = ManifestEntry { arm: demo.arm, images: 0, stamp_nanos: self.stamp_nanos };
            self.manifest.demonstrations.push(entry);
        }
        if let Some(entry) = self.manifest.demonstrations.last_mut() {
            entry.images += 1;
        }
        let head = JointState {
            header: header.clone(),
            name: vec!["HeadYaw".into(), "HeadPitch".into()],
            position: vec![view.head_yaw_rad, view.head_pitch_rad],
            ..JointState::default()
        };
        self.write(HEAD_TOPIC, &head)?;
        let mut image = Image::rgb8(
            Header::new(header.stamp, "CameraBottom_optical_frame"),
            view.frame.width,
            view.frame.height,
        );
        image.data.clone_from(&view.frame.rgb);
        self.write(IMAGE_TOPIC, &image)?;
        self.stamp_nanos += VIEW_PERIOD_NANOS;
        Ok(())
    }

    /// Closes the recording, writes the manifest; returns what to tell the user.
    pub fn finish(self) -> Result<String> {
        let messages = self.writer.finish()?;
        let manifest = manifest_path(&self.path);
        super::write_json(&manifest, &self.manifest)?;
        Ok(format!(
            "{} demonstrations, {} images ({messages} messages) written to {}; manifest {}",
            self.manifest.demonstrations.len(),
            self.manifest.images,
            self.path.display(),
            manifest.display()
        ))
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

fn demo_from(message: &JointTrajectory, index: usize, at: &str) -> Result<Demo> {
    let arm = message.joint_names.first().and_then(|name| Arm::of_joint(name));
    let Some(arm) = arm.filter(|arm| message.joint_names == arm.joint_names().map(String::from).to_vec())
    else {
        bail!("{at}: joint names {:?} are not one arm's six joints in order", message.joint_names);
    };
    let state = |k: usize| -> Result<Point> {
        let positions = message.points.get(k).map(|p| p.positions.as_slice()).unwrap_or_default();
        positions
            .try_into()
            .with_context(|| format!("{at}: point {k} needs 6 positions, has {}", positions.len()))
    };
    if message.points.len() != 2 {
        bail!("{at}: a demonstration has 2 points (initial, final), this one {}", message.points.len());
    }
    Ok(Demo { index, arm, initial: state(0)?, final_angles: state(1)? })
}

fn head_from(message: &JointState, at: &str) -> Result<(f64, f64)> {
    match (message.position_of("HeadYaw"), message.position_of("HeadPitch")) {
        (Some(yaw), Some(pitch)) => Ok((yaw, pitch)),
        _ => bail!("{at}: no HeadYaw and HeadPitch positions"),
    }
}

/// The samples of a demonstrations recording, and the images without a detection.
pub fn read_demos(path: &Path) -> Result<(Vec<Sample>, usize)> {
    let recording = Recording::open(path)?;
    for damage in &recording.damage {
        eprintln!("warning: {}: {damage}", path.display());
    }
    let shown = path.display();
    let mut topic_of = HashMap::new();
    for channel in recording.channels.values() {
        let info = check_schema(channel).with_context(|| format!("{shown}"))?;
        topic_of.insert(channel.id, (channel.topic.as_str(), info.name));
    }
    let (mut demo, mut demos, mut heads) = (None, 0, HashMap::new());
    let mut maker = SampleMaker::new();
    for message in &recording.messages {
        let Some(&(topic, type_name)) = topic_of.get(&message.channel_id) else { continue };
        let at = format!("{shown}: {topic} at {} ns", message.publish_time_nanos);
        match (topic, type_name) {
            (DEMONSTRATION_TOPIC, JointTrajectory::TYPE_NAME) => {
                demo = Some(demo_from(
                    &JointTrajectory::decode(&message.data).with_context(|| at.clone())?,
                    demos,
                    &at,
                )?);
                demos += 1;
            }
            (HEAD_TOPIC, JointState::TYPE_NAME) => {
                let state = JointState::decode(&message.data).with_context(|| at.clone())?;
                heads.insert(message.publish_time_nanos, head_from(&state, &at)?);
            }
            (IMAGE_TOPIC, Image::TYPE_NAME) => {
                let image = Image::decode(&message.data).with_context(|| at.clone())?;
                let Some(demo) = &demo else { bail!("{at}: an image before any {DEMONSTRATION_TOPIC}") };
                let Some(&(yaw, pitch)) = heads.get(&message.publish_time_nanos) else {
                    bail!("{at}: no {HEAD_TOPIC} head state with this image's stamp")
                };
                add_image(&mut maker, demo, (yaw, pitch), &image, &at)?;
            }
            _ => {}
        }
    }
    if demos == 0 {
        bail!("{shown}: no {DEMONSTRATION_TOPIC} messages: not a demonstrations recording (`graspflow collect` writes one)");
    }
    Ok((maker.samples, maker.missed))
}

fn add_image(
    maker: &mut SampleMaker,
    demo: &Demo,
    (yaw, pitch): (f64, f64),
    image: &Image,
    at: &str,
) -> Result<()> {
    let (width, height) = (image.width as usize, image.height as usize);
    if image.encoding != "rgb8" || image.data.len() != width * height * 3 {
        bail!("{at}: graspflow reads rgb8 images of width x height x 3 bytes; this one is {} with {} bytes for {width}x{height}", image.encoding, image.data.len());
    }
    let shown = Shown {
        position: demo.index,
        arm: demo.arm,
        head_yaw_rad: yaw,
        head_pitch_rad: pitch,
        initial: demo.initial,
        final_angles: demo.final_angles,
    };
    maker.add(&shown, &ImageView { width, height, rgb: &image.data })
}
