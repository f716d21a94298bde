//! The NAOqi robot backend: a client of the Python sidecar (`naoqi/graspflow_naoqi.py`), which
//! forwards validated trajectories to `ALMotion.angleInterpolation` on the robot, stops them with
//! `killTasksUsingResources`, reads the measured angles, and takes the bottom camera's frames and
//! calibration from `ALVideoDevice`. One JSON line per request and reply, over a unix socket only
//! the sidecar's user may open. qiBullet's world (`libraries/qibullet/`) speaks the same protocol.

use base64::Engine;
use graspflow_robot::camera::Calibration;
use graspflow_sdk::{Context, NodeError};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;
use std::time::Duration;

/// How long the sidecar may take to answer; NAOqi calls used here return at once.
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

#[derive(Debug, thiserror::Error)]
pub enum SidecarError {
    #[error("NAOqi sidecar at {address}: cannot connect: {cause}")]
    Connect { address: String, cause: String },
    #[error("NAOqi sidecar at {address}: {op}: {cause}")]
    Io { address: String, op: &'static str, cause: String },
    #[error("NAOqi sidecar at {address}: {op} refused: {message}")]
    Refused { address: String, op: &'static str, message: String },
}

/// One camera frame as the sidecar gives it: row-major `rgb8`.
#[derive(Clone, Debug, PartialEq)]
pub struct SidecarFrame {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

/// Where the sidecar listens unless told otherwise (its `--listen`).
pub const DEFAULT_SIDECAR: &str = "/tmp/graspflow-naoqi/sidecar.sock";

/// The robot backend a node's `backend` parameter names: `topic` (none: set-points on a topic
/// only) or `naoqi` (the sidecar at the unix socket `naoqi_sidecar`, default [`DEFAULT_SIDECAR`],
/// connected now).
pub fn backend_from_params(ctx: &Context) -> Result<Option<NaoqiSidecar>, NodeError> {
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let backend: String = ctx.param_or("backend", "topic".to_string())?;
    match backend.as_str() {
        "topic" => Ok(None),
        "naoqi" => {
            let address: String = ctx.param_or("naoqi_sidecar", DEFAULT_SIDECAR.to_string())?;
            NaoqiSidecar::connect(&address).map(Some).map_err(|err| fail(err.to_string()))
        }
        other => Err(fail(format!("parameter backend: {other:?} is not a backend (topic | naoqi)"))),
    }
}

#[derive(Debug)]
pub struct NaoqiSidecar {
    address: String,
    writer: UnixStream,
    reader: BufReader<UnixStream>,
}

impl NaoqiSidecar {
    /// Connects to the sidecar's unix socket at `address` (a path).
    pub fn connect(address: &str) -> Result<Self, SidecarError> {
        let fail = |cause: String| SidecarError::Connect { address: address.to_string(), cause };
        let stream = UnixStream::connect(address).map_err(|e| fail(e.to_string()))?;
        stream.set_read_timeout(Some(REPLY_TIMEOUT)).map_err(|e| fail(e.to_string()))?;
        let reader = BufReader::new(stream.try_clone().map_err(|e| fail(e.to_string()))?);
        Ok(Self { address: address.to_string(), writer: stream, reader })
    }

    /// Starts a validated plan on the robot (`positions` a row per time in `joint_names` order);
    /// returns once NAOqi has taken it.
    pub fn execute(
        &mut self,
        joint_names: &[String],
        times_secs: &[f64],
        positions: &[Vec<f64>],
    ) -> Result<(), SidecarError> {
        let request = json!({
            "op": "execute",
            "names": joint_names,
            "times_secs": times_secs,
            "positions": positions,
        });
        self.request("execute", &request).map(|_| ())
    }

    /// Stops whatever moves `names`: they hold where they are.
    /// `ALMotion.setAngles(names, angles, fraction_max_speed)`: non-blocking, for the head.
    pub fn set_angles(&mut self, names: &[&str], angles: &[f64], fraction: f64) -> Result<(), SidecarError> {
        let request = json!({"op": "set_angles", "names": names, "angles": angles, "fraction": fraction});
        self.request("set_angles", &request).map(|_| ())
    }

    pub fn stop(&mut self, names: &[String]) -> Result<(), SidecarError> {
        self.request("stop", &json!({"op": "stop", "names": names})).map(|_| ())
    }

    /// The measured angles of `names`, radians.
    pub fn angles(&mut self, names: &[String]) -> Result<Vec<f64>, SidecarError> {
        let reply = self.request("angles", &json!({"op": "angles", "names": names}))?;
        let positions = reply["positions"].as_array().map(|a| a.iter().filter_map(Value::as_f64).collect());
        match positions {
            Some(positions) if Vec::len(&positions) == names.len() => Ok(positions),
            _ => Err(self.io("angles", format!("reply without {} positions: {reply}", names.len()))),
        }
    }

    /// The bottom camera's latest frame (`ALVideoDevice.getImageRemote`).
    pub fn image(&mut self) -> Result<SidecarFrame, SidecarError> {
        let reply = self.request("image", &json!({"op": "image"}))?;
        let size = |key: &str| reply[key].as_u64().and_then(|v| u32::try_from(v).ok());
        let (Some(width), Some(height)) = (size("width"), size("height")) else {
            return Err(self.io("image", "reply without width and height".into()));
        };
        if reply["encoding"] != "rgb8" {
            return Err(self.io("image", format!("encoding {} is not rgb8", reply["encoding"])));
        }
        let data = reply["data_b64"].as_str().unwrap_or_default();
        let rgb = base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| self.io("image", format!("data_b64: {e}")))?;
        if rgb.len() != width as usize * height as usize * 3 {
            return Err(self.io("image", format!("{} bytes for {width}x{height} rgb8", rgb.len())));
        }
        Ok(SidecarFrame { width, height, rgb })
    }

    /// The bottom camera's own calibration (pinhole and plumb-bob distortion).
    pub fn camera_info(&mut self) -> Result<Calibration, SidecarError> {
        let reply = self.request("camera_info", &json!({"op": "camera_info"}))?;
        let number = |key: &str| reply[key].as_f64().filter(|v| v.is_finite());
        let distortion: Vec<f64> = reply["distortion"]
            .as_array()
            .map_or_else(Vec::new, |a| a.iter().filter_map(Value::as_f64).collect());
        let fields =
            (number("width"), number("height"), number("fx"), number("fy"), number("cx"), number("cy"));
        match (fields, <[f64; 5]>::try_from(distortion)) {
            ((Some(w), Some(h), Some(fx), Some(fy), Some(cx), Some(cy)), Ok(distortion))
                if fx > 0.0 && fy > 0.0 =>
            {
                Ok(Calibration { width: w as u32, height: h as u32, fx, fy, cx, cy, distortion })
            }
            _ => Err(self.io("camera_info", format!("not a calibration: {reply}"))),
        }
    }

    fn request(&mut self, op: &'static str, request: &Value) -> Result<Value, SidecarError> {
        let line = request.to_string() + "\n";
        self.writer.write_all(line.as_bytes()).map_err(|e| self.io(op, e.to_string()))?;
        let mut reply = String::new();
        match self.reader.read_line(&mut reply) {
            Ok(0) => return Err(self.io(op, "the sidecar closed the connection".into())),
            Ok(_) => {}
            Err(e) => return Err(self.io(op, e.to_string())),
        }
        let reply: Value =
            serde_json::from_str(&reply).map_err(|e| self.io(op, format!("bad reply: {e}")))?;
        if reply["ok"] == true {
            Ok(reply)
        } else {
            let message = reply["error"].as_str().unwrap_or("no reason given").to_string();
            Err(SidecarError::Refused { address: self.address.clone(), op, message })
        }
    }

    fn io(&self, op: &'static str, cause: String) -> SidecarError {
        SidecarError::Io { address: self.address.clone(), op, cause }
    }
}
