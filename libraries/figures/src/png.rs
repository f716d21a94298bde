//! The PNG writer: 8-bit RGB rows, top to bottom, as plotters draws into its buffer and the
//! simulator renders its frames.

use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("writing {}: {cause}", path.display())]
pub struct PngError {
    pub path: PathBuf,
    pub cause: ::png::EncodingError,
}

/// Writes `rgb` (`width` x `height` x 3 bytes) to `path` as a PNG.
pub fn write_rgb(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), PngError> {
    encode_file(path, width, height, rgb).map_err(|cause| PngError { path: path.to_path_buf(), cause })
}

fn encode_file(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), ::png::EncodingError> {
    let mut file = BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = ::png::Encoder::new(&mut file, width, height);
    encoder.set_color(::png::ColorType::Rgb);
    encoder.set_depth(::png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(rgb)?;
    // Flushed here, not on drop, so a full disk is an error rather than a truncated file.
    file.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::write_rgb;

    #[test]
    fn a_written_picture_reads_back_as_the_same_pixels() {
        let path = std::env::temp_dir().join(format!("graspflow-figures-{}.png", std::process::id()));
        let rgb: Vec<u8> = (0..4 * 3 * 3).map(|i| (i * 7) as u8).collect();
        write_rgb(&path, 4, 3, &rgb).expect("written");
        let file = std::io::BufReader::new(std::fs::File::open(&path).expect("the file"));
        let mut reader = ::png::Decoder::new(file).read_info().expect("a PNG");
        let mut pixels = vec![0; reader.output_buffer_size().expect("size")];
        reader.next_frame(&mut pixels).expect("pixels");
        let _ = std::fs::remove_file(&path);
        assert_eq!(pixels, rgb);
    }

    #[test]
    fn an_unwritable_path_is_named_in_the_error() {
        let err = write_rgb(std::path::Path::new("/nonexistent/dir/x.png"), 1, 1, &[0, 0, 0])
            .expect_err("no such folder");
        assert!(err.to_string().starts_with("writing /nonexistent/dir/x.png: "), "{err}");
    }
}
