//! The RGB image every figure is drawn into, and its PNG file.

use std::path::{Path, PathBuf};

use super::error::{FigureError, draw_error};

/// A PNG that cannot be read: the file and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct ReadPngError {
    pub path: PathBuf,
    pub message: String,
}

/// An RGB image, 8 bits per channel, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    pub fn new(width: u32, height: u32) -> Self {
        Image {
            width,
            height,
            rgb: vec![255; width as usize * height as usize * 3],
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// PNG bytes: an indexed palette when the image has at most 256 colours (it is then much
    /// smaller), RGB otherwise; best compression with adaptive filtering.
    pub fn png_bytes(&self) -> Result<Vec<u8>, FigureError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_compression(png::Compression::Best);
            enc.set_depth(png::BitDepth::Eight);
            let palette = self.palette();
            let data = match &palette {
                Some((colours, indices)) => {
                    enc.set_color(png::ColorType::Indexed);
                    enc.set_palette(colours.iter().flatten().copied().collect::<Vec<u8>>());
                    enc.set_filter(png::FilterType::NoFilter);
                    indices.clone()
                }
                None => {
                    enc.set_color(png::ColorType::Rgb);
                    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
                    self.rgb.clone()
                }
            };
            let mut w = enc.write_header().map_err(draw_error)?;
            w.write_image_data(&data).map_err(draw_error)?;
            w.finish().map_err(draw_error)?;
        }
        Ok(out)
    }

    fn palette(&self) -> Option<(Vec<[u8; 3]>, Vec<u8>)> {
        let mut colours: Vec<[u8; 3]> = Vec::new();
        let mut index = std::collections::HashMap::new();
        let mut indices = Vec::with_capacity(self.rgb.len() / 3);
        for px in self.rgb.chunks_exact(3) {
            let c = [px[0], px[1], px[2]];
            let i = match index.get(&c) {
                Some(&i) => i,
                None => {
                    if colours.len() == 256 {
                        return None;
                    }
                    colours.push(c);
                    index.insert(c, (colours.len() - 1) as u8);
                    (colours.len() - 1) as u8
                }
            };
            indices.push(i);
        }
        Some((colours, indices))
    }

    /// Reads a PNG written by [`Image::write_png`] (or any 8-bit RGB/RGBA/indexed/grey PNG).
    pub fn read_png(path: &Path) -> Result<Image, ReadPngError> {
        let bad = |e: &dyn std::fmt::Display| ReadPngError {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let file = std::fs::File::open(path).map_err(|e| bad(&e))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = dec.read_info().map_err(|e| bad(&e))?;
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).map_err(|e| bad(&e))?;
        let channels = info.color_type.samples();
        let mut rgb = Vec::with_capacity(info.width as usize * info.height as usize * 3);
        for px in buf[..info.buffer_size()].chunks_exact(channels) {
            match channels {
                1 | 2 => rgb.extend_from_slice(&[px[0], px[0], px[0]]),
                _ => rgb.extend_from_slice(&px[..3]),
            }
        }
        Ok(Image {
            width: info.width,
            height: info.height,
            rgb,
        })
    }

    /// Writes the image as PNG through the output's temporary file and rename, so neither an
    /// error nor an interrupt leaves a partial file.
    pub fn write_png(&self, path: &Path) -> Result<(), FigureError> {
        check_writable(path)?;
        let bytes = self.png_bytes()?;
        crate::output::write_atomic(path, |w| std::io::Write::write_all(w, &bytes)).map_err(|e| {
            FigureError::Write {
                path: path.to_path_buf(),
                message: e.to_string(),
            }
        })
    }
}

fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Fails early (before any planning) when `path` cannot be written: its folder is missing, is
/// not writable, or `path` is a folder.
pub fn check_writable(path: &Path) -> Result<(), FigureError> {
    let fail = |message: String| FigureError::Write {
        path: path.to_path_buf(),
        message,
    };
    if path.as_os_str().is_empty() {
        return Err(fail("empty file name".into()));
    }
    if path.is_dir() {
        return Err(fail(
            "is a folder; give a file name such as cost.png".into(),
        ));
    }
    let dir = parent_of(path);
    if !dir.is_dir() {
        return Err(fail(format!("folder {} does not exist", dir.display())));
    }
    let probe = dir.join(format!(".pivot-figure-probe-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(|e| fail(e.to_string()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let mut img = Image::new(200, 170);
        for (i, v) in img.rgb.iter_mut().enumerate() {
            *v = (i % 251) as u8;
        }
        let dir = std::env::temp_dir().join(format!("pivot-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.png");
        img.write_png(&p).unwrap();
        assert_eq!(Image::read_png(&p).unwrap(), img);
        let mut flat = Image::new(200, 170);
        flat.rgb[0] = 3;
        flat.write_png(&p).unwrap();
        assert_eq!(Image::read_png(&p).unwrap(), flat);
        let _ = std::fs::remove_dir_all(dir);
    }
}
