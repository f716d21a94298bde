//! Video files and devices through OpenCV (feature `opencv`).
#![cfg(feature = "opencv")]

use graspflow_camera::capture::CaptureSource;
use graspflow_camera::convert::{to_rgb8, Layout};
use opencv::core::{Mat, Scalar, Size, CV_8UC3};
use opencv::prelude::*;
use opencv::videoio::{VideoWriter, VideoWriterTrait};

#[test]
fn a_video_file_plays_to_its_end_as_rgb8() {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-video", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("clip.avi");
    let fourcc = VideoWriter::fourcc('M', 'J', 'P', 'G').expect("fourcc");
    let mut writer = VideoWriter::new(&path, fourcc, 30.0, Size::new(640, 480), true).expect("writer");
    assert!(writer.is_opened().expect("opened"), "OpenCV cannot write {}", path.display());
    for i in 0..6 {
        // BGR: a blue-ish frame whose red channel grows.
        let frame = Mat::new_rows_cols_with_default(
            480,
            640,
            CV_8UC3,
            Scalar::new(200.0, 30.0, 20.0 * f64::from(i), 0.0),
        )
        .expect("frame");
        writer.write(&frame).expect("write");
    }
    writer.release().expect("release");
    let mut source = CaptureSource::open_file(&path).expect("open");
    let mut frames = Vec::new();
    while let Some(frame) = source.next_frame() {
        frames.push(frame.expect("decodes"));
    }
    assert_eq!(frames.len(), 6);
    let first = &frames[0];
    assert_eq!((first.width, first.height, first.layout), (640, 480, Layout::Bgr));
    let rgb = to_rgb8(first, 320, 240).expect("convert");
    let centre = &rgb[(120 * 320 + 160) * 3..(120 * 320 + 160) * 3 + 3];
    assert!(centre[2] > 150 && centre[0] < 40, "blue stays blue after BGR to RGB: {centre:?}");
}

#[test]
fn missing_files_and_devices_are_errors_naming_them() {
    let err = CaptureSource::open_file(std::path::Path::new("/nonexistent/clip.mp4")).expect_err("missing");
    assert!(err.to_string().contains("/nonexistent/clip.mp4"), "{err}");
    let err = CaptureSource::open_device("/dev/graspflow-no-such-camera").expect_err("no device");
    assert!(err.to_string().contains("/dev/graspflow-no-such-camera"), "{err}");
}
