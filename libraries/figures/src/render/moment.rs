//! What a recording holds at one moment: the newest of each thing at or before it.

use super::error::{RenderError, CAMERA_TOPIC};
use graspflow_recording::{Recorded, Recording};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::foxglove_msgs::ImageAnnotations;
use graspflow_schemas::geometry_msgs::{Point, TransformStamped};
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::tf2_msgs::TFMessage;
use graspflow_schemas::visualization_msgs::{Marker, MARKER_DELETE, MARKER_LINE_STRIP};
use graspflow_schemas::Message;
use nalgebra::Isometry3;
use std::collections::BTreeMap;

#[derive(Debug, Default)]
pub struct Moment {
    pub image: Option<Image>,
    /// The annotation of that frame (matched by stamp), if one was recorded.
    pub annotation: Option<ImageAnnotations>,
    /// Every frame's pose in the torso, and each frame's parent.
    pub poses: BTreeMap<String, Isometry3<f64>>,
    pub parents: BTreeMap<String, String>,
    pub hand_path: Vec<Point>,
    pub hand_path_rgb: (f32, f32, f32),
    /// The sim's boxes (table, cube, mark) by namespace and id.
    pub boxes: BTreeMap<(String, i32), Marker>,
}

/// Seconds from the start to the first hand path, if the recording holds one.
pub fn first_hand_path_secs(recording: &Recording) -> Option<f64> {
    let start = recording.messages.iter().map(|m| m.log_time_nanos).min()?;
    let first = recording.messages.iter().filter(|m| recording.topic_of(m) == Some("/trajectory/hand_path"));
    first.map(|m| m.log_time_nanos).min().map(|t| (t - start) as f64 * 1e-9)
}

impl Moment {
    pub fn of(recording: &Recording, at_secs: f64) -> Result<Self, RenderError> {
        let mut messages: Vec<&Recorded> = recording.messages.iter().collect();
        messages.sort_by_key(|m| m.log_time_nanos);
        let (Some(first), Some(last)) = (messages.first(), messages.last()) else {
            return Err(RenderError::Empty { path: recording.path.clone() });
        };
        let duration_secs = (last.log_time_nanos - first.log_time_nanos) as f64 * 1e-9;
        if !(0.0..=duration_secs).contains(&at_secs) {
            return Err(RenderError::OutOfRange { path: recording.path.clone(), at_secs, duration_secs });
        }
        let until = first.log_time_nanos + (at_secs * 1e9) as u64;
        let mut moment = Moment::default();
        let mut annotations: BTreeMap<Time, ImageAnnotations> = BTreeMap::new();
        let mut transforms: BTreeMap<String, TransformStamped> = BTreeMap::new();
        for message in messages.into_iter().take_while(|m| m.log_time_nanos <= until) {
            let Some(channel) = recording.channels.get(&message.channel_id) else { continue };
            moment.take(
                &channel.topic,
                &channel.schema_name,
                &message.data,
                &mut annotations,
                &mut transforms,
            );
        }
        moment.finish(recording, annotations, transforms)
    }

    /// Keeps one message if it is of a kind the picture draws; undecodable ones are skipped.
    fn take(
        &mut self,
        topic: &str,
        schema: &str,
        data: &[u8],
        annotations: &mut BTreeMap<Time, ImageAnnotations>,
        transforms: &mut BTreeMap<String, TransformStamped>,
    ) {
        match schema {
            _ if schema == Image::TYPE_NAME && topic == CAMERA_TOPIC => self.image = Image::decode(data).ok(),
            _ if schema == ImageAnnotations::TYPE_NAME => {
                if let Ok(annotation) = ImageAnnotations::decode(data) {
                    annotations.insert(stamp_of(&annotation), annotation);
                }
            }
            _ if schema == TFMessage::TYPE_NAME => {
                for t in TFMessage::decode(data).map(|m| m.transforms).unwrap_or_default() {
                    transforms.insert(t.child_frame_id.clone(), t);
                }
            }
            _ if schema == Marker::TYPE_NAME => {
                if let Ok(marker) = Marker::decode(data) {
                    self.marker(marker);
                }
            }
            _ => {}
        }
    }

    fn marker(&mut self, marker: Marker) {
        if marker.ns == "hand_path" {
            if marker.marker_type == MARKER_LINE_STRIP {
                self.hand_path_rgb = (marker.color.r, marker.color.g, marker.color.b);
                self.hand_path = marker.points;
            }
        } else if marker.action == MARKER_DELETE {
            self.boxes.remove(&(marker.ns, marker.id));
        } else {
            self.boxes.insert((marker.ns.clone(), marker.id), marker);
        }
    }

    fn finish(
        mut self,
        recording: &Recording,
        mut annotations: BTreeMap<Time, ImageAnnotations>,
        transforms: BTreeMap<String, TransformStamped>,
    ) -> Result<Self, RenderError> {
        if self.image.is_none() && transforms.is_empty() {
            return Err(RenderError::NothingToDraw { path: recording.path.clone() });
        }
        if let Some(image) = &self.image {
            self.annotation = annotations.remove(&image.header.stamp);
        }
        let transforms: Vec<TransformStamped> = transforms.into_values().collect();
        self.parents =
            transforms.iter().map(|t| (t.child_frame_id.clone(), t.header.frame_id.clone())).collect();
        self.poses = graspflow_visualization::tf_tree::poses_in("torso", &transforms);
        Ok(self)
    }
}

fn stamp_of(annotation: &ImageAnnotations) -> Time {
    let circles = annotation.circles.iter().map(|c| c.timestamp);
    let texts = annotation.texts.iter().map(|t| t.timestamp);
    circles.chain(texts).next().unwrap_or_default()
}
