//! The `camera` node program (ports and parameters in the crate docs).

use crate::convert::{to_rgb8, Layout, RawFrame};
use crate::folder::{FolderError, FolderSource};
use crate::reference::Remap;
use graspflow_naoqi::{NaoqiSidecar, DEFAULT_SIDECAR};
use graspflow_robot::camera::Calibration;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::{CameraInfo, Image};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{
    Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger, POLL_INTERVAL,
};
use graspflow_transport::{Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "camera",
    summary: "camera frames from the simulator, a folder of PNGs, a video file or a device",
    params: &[
        ParamInfo::new("source", ParamKind::String, "sim | folder | video | device | naoqi (sim)"),
        ParamInfo::new("naoqi_sidecar", ParamKind::String, "the NAOqi sidecar's socket (naoqi source)"),
        ParamInfo::new(
            "reference",
            ParamKind::String,
            "naoqi source: the camera frames are remapped to, pepper_bottom | none (pepper_bottom)",
        ),
        ParamInfo::new("path", ParamKind::String, "folder or video file"),
        ParamInfo::new("device", ParamKind::Any, "V4L2 index or device path (device source)"),
        ParamInfo::new("fps", ParamKind::PositiveNumber, "frames per second of folder and video (30)"),
        ParamInfo::new("width", ParamKind::Count, "published width (320)"),
        ParamInfo::new("height", ParamKind::Count, "published height (240)"),
        ParamInfo::new("loop", ParamKind::Bool, "repeat a folder or video (false)"),
        ParamInfo::new("frame_id", ParamKind::String, "frame of the images (CameraBottom_optical_frame)"),
        ParamInfo::new(
            "calibration",
            ParamKind::String,
            "intrinsics on camera_info: pepper_bottom (pepper_bottom)",
        ),
    ],
    inputs: Ports::Fixed(&[PortInfo { name: "input", msg_type: Some(Image::TYPE_NAME) }]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "image", msg_type: Some(Image::TYPE_NAME) },
        PortInfo { name: "camera_info", msg_type: Some(CameraInfo::TYPE_NAME) },
    ]),
    trigger: Trigger::Inputs,
};

enum Source {
    Sim(Subscriber<Image>),
    /// `ALVideoDevice` through the NAOqi sidecar (a real Pepper, or qiBullet's world), each frame
    /// remapped to the reference camera when one is set; with the calibration `camera_info` says
    /// (the reference's, else the camera's own).
    Naoqi(NaoqiSidecar, Option<Remap>, Calibration),
    Folder(FolderSource),
    #[cfg(feature = "opencv")]
    Capture(crate::capture::CaptureSource),
}

/// What happened to one attempt at a frame.
enum Next {
    Frame(Image),
    Skip(String),
    Nothing,
    End,
}

struct Camera {
    width: usize,
    height: usize,
    frame_id: String,
    /// The calibration at the published size and where it goes, when `camera_info` is wired.
    info: Option<(Calibration, Publisher<CameraInfo>)>,
    published: u64,
    skipped: u64,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let mut camera = Camera {
        width: ctx.param_or("width", 320usize)?,
        height: ctx.param_or("height", 240usize)?,
        frame_id: ctx.param_or("frame_id", "CameraBottom_optical_frame".to_string())?,
        info: None,
        published: 0,
        skipped: 0,
    };
    if camera.width == 0 || camera.height == 0 {
        return Err(fail("parameters width and height must be at least 1".into()));
    }
    camera.info = camera_info_output(ctx, camera.width as u32, camera.height as u32)?;
    let mut source = open_source(ctx)?;
    if let (Source::Naoqi(_, _, published), Some((calibration, _))) = (&source, camera.info.as_mut()) {
        *calibration = *published;
    }
    let output = ctx.output::<Image>("image")?;
    let period = Duration::from_secs_f64(1.0 / ctx.param_or("fps", 30.0)?);
    let mut next_due = Instant::now();
    while !ctx.should_stop() {
        if !matches!(source, Source::Sim(_)) {
            std::thread::sleep(next_due.saturating_duration_since(Instant::now()));
            next_due += period;
        }
        if !camera.step(&mut source, &output)? {
            break;
        }
    }
    tracing::info!(published = camera.published, skipped = camera.skipped, "camera done");
    Ok(())
}

/// The `camera_info` output with its calibration scaled to the published size, if it is wired.
fn camera_info_output(
    ctx: &Context,
    width: u32,
    height: u32,
) -> Result<Option<(Calibration, Publisher<CameraInfo>)>, NodeError> {
    let name: String = ctx.param_or("calibration", "pepper_bottom".to_string())?;
    let calibration = match name.as_str() {
        "pepper_bottom" => Calibration::PEPPER_BOTTOM.scaled_to(width, height),
        other => {
            return Err(NodeError::Failed {
                node: ctx.id().to_string(),
                message: format!("parameter calibration: unknown calibration {other:?} (pepper_bottom)"),
            })
        }
    };
    Ok(ctx.optional_output("camera_info")?.map(|output| (calibration, output)))
}

/// The sidecar named by `naoqi_sidecar`, and the remap of its camera to `reference`.
fn open_naoqi(ctx: &Context) -> Result<Source, NodeError> {
    let address: String = ctx.param_or("naoqi_sidecar", DEFAULT_SIDECAR.to_string())?;
    let fail = |message: String| failed(ctx, SourceError::Naoqi(message));
    let mut sidecar = NaoqiSidecar::connect(&address).map_err(|e| fail(e.to_string()))?;
    let own = sidecar.camera_info().map_err(|e| fail(format!("the camera must be calibrated: {e}")))?;
    let reference: String = ctx.param_or("reference", "pepper_bottom".to_string())?;
    let remap = match reference.as_str() {
        "none" => None,
        "pepper_bottom" => Some(Remap::new(own, Calibration::PEPPER_BOTTOM.scaled_to(own.width, own.height))),
        other => {
            return Err(fail(format!("parameter reference: unknown camera {other:?} (pepper_bottom, none)")))
        }
    };
    tracing::info!(fx = own.fx, fy = own.fy, cx = own.cx, cy = own.cy, %reference, "NAOqi camera");
    let published = remap.as_ref().map_or(own, |remap| *remap.reference());
    Ok(Source::Naoqi(sidecar, remap, published))
}

/// Why the configured source did not open.
#[derive(Debug, thiserror::Error)]
enum SourceError {
    #[error("source {0} needs parameter path")]
    NoPath(String),
    #[error("{0}")]
    Folder(FolderError),
    #[cfg(feature = "opencv")]
    #[error("{0}")]
    Capture(crate::capture::CaptureOpenError),
    #[cfg(not(feature = "opencv"))]
    #[error("source {0} needs graspflow built with `--features opencv`")]
    NeedsOpenCv(String),
    #[error("source naoqi: {0}")]
    Naoqi(String),
    #[error("parameter source: unknown source {0:?} (sim, folder, video, device, naoqi)")]
    Unknown(String),
}

fn open_source(ctx: &Context) -> Result<Source, NodeError> {
    let name: String = ctx.param_or("source", "sim".to_string())?;
    match name.as_str() {
        "sim" => Ok(Source::Sim(ctx.input::<Image>("input")?)),
        "naoqi" => open_naoqi(ctx),
        "folder" => {
            let looping: bool = ctx.param_or("loop", false)?;
            let folder = FolderSource::open(&path_param(ctx, &name)?, looping)
                .map_err(|e| failed(ctx, SourceError::Folder(e)))?;
            tracing::info!(files = folder.len(), "playing a folder");
            Ok(Source::Folder(folder))
        }
        #[cfg(feature = "opencv")]
        "video" | "device" => open_capture(ctx, &name),
        #[cfg(not(feature = "opencv"))]
        "video" | "device" => Err(failed(ctx, SourceError::NeedsOpenCv(name.clone()))),
        other => Err(failed(ctx, SourceError::Unknown(other.into()))),
    }
}

/// A video file (`path`) or a device (`device`: a V4L2 index or a device path).
#[cfg(feature = "opencv")]
fn open_capture(ctx: &Context, name: &str) -> Result<Source, NodeError> {
    use crate::capture::CaptureSource;
    let capture = if name == "video" {
        CaptureSource::open_file(&path_param(ctx, name)?)
    } else {
        let device: serde_json::Value = ctx.param_or("device", serde_json::json!(0))?;
        CaptureSource::open_device(&device.as_str().map_or_else(|| device.to_string(), str::to_string))
    };
    capture.map(Source::Capture).map_err(|e| failed(ctx, SourceError::Capture(e)))
}

/// Parameter `path`, which `source` needs.
fn path_param(ctx: &Context, source: &str) -> Result<PathBuf, NodeError> {
    let path: Option<PathBuf> = ctx.param_or("path", None)?;
    path.ok_or_else(|| failed(ctx, SourceError::NoPath(source.into())))
}

/// The node's own failure, as the SDK reports one: naming the node.
fn failed(ctx: &Context, err: SourceError) -> NodeError {
    NodeError::Failed { node: ctx.id().to_string(), message: err.to_string() }
}

impl Camera {
    /// One frame in, one out (or a counted skip); false once the source has ended.
    fn step(&mut self, source: &mut Source, output: &Publisher<Image>) -> Result<bool, NodeError> {
        match self.next(source) {
            Next::Frame(image) => {
                output.publish(&image)?;
                if let Some((calibration, info)) = &self.info {
                    info.publish(&calibration.camera_info(image.header.clone()))?;
                }
                self.published += 1;
            }
            Next::Skip(reason) => {
                self.skipped += 1;
                tracing::warn!(skipped = self.skipped, "skipped a frame: {reason}");
            }
            Next::Nothing => {}
            Next::End => return Ok(false),
        }
        Ok(true)
    }

    fn next(&mut self, source: &mut Source) -> Next {
        match source {
            Source::Sim(input) => match input.recv_timeout(POLL_INTERVAL) {
                Ok(Some(image)) => self.pass_through(image),
                Ok(None) => Next::Nothing,
                Err(err) => Next::Skip(err.to_string()),
            },
            Source::Folder(folder) => self.file_frame(folder.next_frame()),
            Source::Naoqi(sidecar, remap, _) => self.naoqi_frame(sidecar, remap.as_ref()),
            #[cfg(feature = "opencv")]
            Source::Capture(capture) => self.file_frame(capture.next_frame()),
        }
    }

    /// A frame from a folder or a capture; one that failed is skipped with its error.
    fn file_frame(&self, frame: Option<Result<RawFrame, impl std::fmt::Display>>) -> Next {
        match frame {
            None => Next::End,
            Some(Err(err)) => Next::Skip(err.to_string()),
            Some(Ok(raw)) => self.image(Header::new(Time::now(), self.frame_id.as_str()), &raw),
        }
    }

    /// The camera's latest frame through the sidecar, remapped to the reference camera if set.
    fn naoqi_frame(&self, sidecar: &mut NaoqiSidecar, remap: Option<&Remap>) -> Next {
        let header = Header::new(Time::now(), self.frame_id.as_str());
        match sidecar.image() {
            Err(err) => Next::Skip(err.to_string()),
            Ok(frame) => {
                let samples = match remap {
                    Some(remap) => remap.apply(&frame.rgb),
                    None => frame.rgb,
                };
                let raw = RawFrame {
                    width: frame.width as usize,
                    height: frame.height as usize,
                    layout: Layout::Rgb,
                    samples,
                };
                self.image(header, &raw)
            }
        }
    }

    fn pass_through(&self, image: Image) -> Next {
        let fits = image.encoding == "rgb8"
            && (image.width as usize, image.height as usize) == (self.width, self.height);
        if fits && image.step == image.width * 3 && image.data.len() == self.width * self.height * 3 {
            return Next::Frame(image);
        }
        let layout = match image.encoding.as_str() {
            "rgb8" => Layout::Rgb,
            "bgr8" => Layout::Bgr,
            "rgba8" => Layout::Rgba,
            "mono8" => Layout::Gray,
            other => return Next::Skip(format!("encoding {other:?} is not rgb8, bgr8, rgba8 or mono8")),
        };
        let raw = RawFrame {
            width: image.width as usize,
            height: image.height as usize,
            layout,
            samples: image.data,
        };
        self.image(image.header, &raw)
    }

    fn image(&self, header: Header, raw: &RawFrame) -> Next {
        match to_rgb8(raw, self.width, self.height) {
            Ok(data) => {
                let mut image = Image::rgb8(header, self.width as u32, self.height as u32);
                image.data = data;
                Next::Frame(image)
            }
            Err(err) => Next::Skip(err.to_string()),
        }
    }
}
