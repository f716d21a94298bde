//! Pixel conversion and the folder source: every PNG flavour becomes rgb8 at the configured size; a
//! file that cannot be read is an error naming it, and the source goes on.

use graspflow_camera::convert::{to_rgb8, Layout, RawFrame};
use graspflow_camera::folder::{FolderError, FolderSource};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-camera-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn write_png(path: &Path, width: u32, height: u32, color: png::ColorType, depth: png::BitDepth, data: &[u8]) {
    let file = std::fs::File::create(path).expect("create png");
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    encoder.write_header().expect("header").write_image_data(data).expect("data");
}

#[test]
fn layouts_convert_to_rgb8() {
    let frame = |layout, samples: Vec<u8>| RawFrame { width: 1, height: 1, layout, samples };
    assert_eq!(to_rgb8(&frame(Layout::Gray, vec![9]), 1, 1), Ok(vec![9, 9, 9]));
    assert_eq!(to_rgb8(&frame(Layout::GrayAlpha, vec![9, 255]), 1, 1), Ok(vec![9, 9, 9]));
    assert_eq!(to_rgb8(&frame(Layout::Rgba, vec![1, 2, 3, 4]), 1, 1), Ok(vec![1, 2, 3]));
    assert_eq!(to_rgb8(&frame(Layout::Bgr, vec![1, 2, 3]), 1, 1), Ok(vec![3, 2, 1]));
    let short = to_rgb8(&frame(Layout::Rgb, vec![1, 2]), 1, 1).expect_err("two bytes are no rgb pixel");
    assert_eq!((short.needed, short.have), (3, 2));
}

#[test]
fn resizing_keeps_flat_colour_and_halves_a_ramp() {
    let flat =
        RawFrame { width: 640, height: 480, layout: Layout::Rgb, samples: [10, 200, 30].repeat(640 * 480) };
    let out = to_rgb8(&flat, 320, 240).expect("resize");
    assert_eq!(out.len(), 320 * 240 * 3);
    assert!(out.chunks(3).all(|p| p == [10, 200, 30]));
    // A horizontal ramp 0, 2, 4, ...: halving the width averages neighbours.
    let ramp: Vec<u8> = (0..8).map(|x| x * 2).collect();
    let out = to_rgb8(&RawFrame { width: 8, height: 1, layout: Layout::Gray, samples: ramp }, 4, 1)
        .expect("resize");
    let reds: Vec<u8> = out.chunks(3).map(|p| p[0]).collect();
    assert_eq!(reds, [1, 5, 9, 13]);
}

#[test]
fn a_folder_plays_every_png_flavour_in_name_order_and_skips_a_broken_file() {
    let dir = scratch("folder");
    write_png(&dir.join("a.png"), 320, 240, png::ColorType::Rgb, png::BitDepth::Eight, &[50; 320 * 240 * 3]);
    write_png(&dir.join("b.png"), 4, 2, png::ColorType::Grayscale, png::BitDepth::Sixteen, &[0x80; 16]);
    write_png(&dir.join("c.png"), 2, 2, png::ColorType::Rgba, png::BitDepth::Eight, &[7; 16]);
    std::fs::write(dir.join("d.png"), b"not a png").expect("write");
    std::fs::write(dir.join("notes.txt"), b"ignored").expect("write");
    let mut folder = FolderSource::open(&dir, false).expect("open");
    assert_eq!(folder.len(), 4);
    let a = folder.next_frame().expect("a").expect("decodes");
    assert_eq!((a.width, a.height, a.layout), (320, 240, Layout::Rgb));
    let b = folder.next_frame().expect("b").expect("decodes");
    assert_eq!((b.layout, b.samples.len()), (Layout::Gray, 8), "16-bit gray stripped to 8");
    assert_eq!(to_rgb8(&b, 320, 240).expect("convert").len(), 320 * 240 * 3);
    let c = folder.next_frame().expect("c").expect("decodes");
    assert_eq!(c.layout, Layout::Rgba);
    let broken = folder.next_frame().expect("d").expect_err("not a PNG");
    assert!(broken.to_string().contains("d.png"), "{broken}");
    assert!(folder.next_frame().is_none(), "the folder ends");
}

#[test]
fn a_looping_folder_starts_over() {
    let dir = scratch("loop");
    write_png(&dir.join("only.png"), 1, 1, png::ColorType::Rgb, png::BitDepth::Eight, &[1, 2, 3]);
    let mut folder = FolderSource::open(&dir, true).expect("open");
    for _ in 0..3 {
        assert!(folder.next_frame().expect("loops").is_ok());
    }
}

#[test]
fn a_missing_or_empty_folder_is_an_error_naming_it() {
    let missing = std::env::temp_dir().join("graspflow-test-no-such-folder");
    let err = FolderSource::open(&missing, false).expect_err("missing");
    assert!(
        matches!(err, FolderError::Read { .. }) && err.to_string().contains("graspflow-test-no-such-folder")
    );
    let empty = scratch("empty");
    let err = FolderSource::open(&empty, false).expect_err("empty");
    assert!(matches!(err, FolderError::Empty { .. }) && err.to_string().contains("no .png files"), "{err}");
}
