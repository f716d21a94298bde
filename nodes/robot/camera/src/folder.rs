//! Frames from a folder of PNG files, in name order; optionally looping.

use crate::convert::{Layout, RawFrame};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("cannot read folder {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("folder {path} holds no .png files")]
    Empty { path: PathBuf },
}

/// One file that could not be made into a frame; the source goes on with the next.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {cause}")]
pub struct FileError {
    pub path: PathBuf,
    pub cause: PngError,
}

/// Why a PNG file gave no frame.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    #[error("{0}")]
    Open(std::io::Error),
    #[error("{0}")]
    Decode(png::DecodingError),
    #[error("image too large")]
    TooLarge,
    #[error("indexed colour left after expansion")]
    Indexed,
}

#[derive(Debug)]
pub struct FolderSource {
    files: Vec<PathBuf>,
    next: usize,
    looping: bool,
}

impl FolderSource {
    pub fn open(folder: &Path, looping: bool) -> Result<Self, FolderError> {
        let read = |source| FolderError::Read { path: folder.to_path_buf(), source };
        let mut files = Vec::new();
        for entry in std::fs::read_dir(folder).map_err(read)? {
            let path = entry.map_err(read)?.path();
            if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
                files.push(path);
            }
        }
        if files.is_empty() {
            return Err(FolderError::Empty { path: folder.to_path_buf() });
        }
        files.sort();
        Ok(Self { files, next: 0, looping })
    }

    pub fn len(&self) -> usize {
        self.files.len()
    }

    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// The next file's frame, `None` at the end of a folder that does not loop.
    pub fn next_frame(&mut self) -> Option<Result<RawFrame, FileError>> {
        if self.next == self.files.len() {
            if !self.looping {
                return None;
            }
            self.next = 0;
        }
        let path = &self.files[self.next];
        self.next += 1;
        Some(decode_png(path).map_err(|cause| FileError { path: path.clone(), cause }))
    }
}

/// Any PNG (palette, gray, 16-bit, alpha) as 8-bit samples.
pub fn decode_png(path: &Path) -> Result<RawFrame, PngError> {
    let file = std::fs::File::open(path).map_err(PngError::Open)?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(PngError::Decode)?;
    let size = reader.output_buffer_size().ok_or(PngError::TooLarge)?;
    let mut samples = vec![0; size];
    let info = reader.next_frame(&mut samples).map_err(PngError::Decode)?;
    samples.truncate(info.buffer_size());
    let layout = match info.color_type {
        png::ColorType::Grayscale => Layout::Gray,
        png::ColorType::GrayscaleAlpha => Layout::GrayAlpha,
        png::ColorType::Rgb => Layout::Rgb,
        png::ColorType::Rgba => Layout::Rgba,
        png::ColorType::Indexed => return Err(PngError::Indexed),
    };
    Ok(RawFrame { width: info.width as usize, height: info.height as usize, layout, samples })
}
