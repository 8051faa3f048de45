//! Label images: one 16-bit grey PNG pixel per cell holding its region's id (0 for none), the
//! image's top row first, as segmentation benchmarks and tools exchange them.

use super::FormatError;
use std::path::Path;

/// Encodes `labels` (row-major, row 0 at the *bottom*, as grids store cells) as a 16-bit grey
/// PNG of `width` × `height` pixels, row 0 at the top. `file` names the target in errors.
pub fn encode_label_png(
    width: usize,
    height: usize,
    labels: &[u32],
    file: &str,
) -> Result<Vec<u8>, FormatError> {
    if labels.len() != width * height {
        return Err(FormatError::new(file, format!("{} labels for {width} × {height} cells", labels.len())));
    }
    if let Some(&big) = labels.iter().find(|&&l| l > u16::MAX as u32) {
        return Err(FormatError::new(
            file,
            format!("label {big} does not fit a 16-bit image (at most 65535)"),
        ));
    }
    let (w, h) = (u32::try_from(width), u32::try_from(height));
    let (Ok(w), Ok(h)) = (w, h) else {
        return Err(FormatError::new(file, "the image is too large for PNG"));
    };
    let mut pixels = Vec::with_capacity(width * height);
    for r in 0..height {
        let j = height - 1 - r;
        pixels.extend(labels[j * width..(j + 1) * width].iter().map(|&l| l as u16));
    }
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w, h, pixels)
        .ok_or_else(|| FormatError::new(file, "label buffer of the wrong size"))?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageOutputFormat::Png)
        .map_err(|e| FormatError::new(file, format!("cannot encode the PNG: {e}")))?;
    Ok(out.into_inner())
}

/// Writes [`encode_label_png`] to `path` through a temporary file and a rename.
pub fn write_label_png(path: &Path, width: usize, height: usize, labels: &[u32]) -> Result<(), FormatError> {
    let file = path.display().to_string();
    let bytes = encode_label_png(width, height, labels, &file)?;
    super::write_atomically(path, &bytes).map_err(|e| FormatError::new(&file, format!("cannot write: {e}")))
}

/// Reads a label image (any grey PNG, 8 or 16 bits): (width, height, labels with row 0 at the
/// bottom).
pub fn read_label_png(path: &Path) -> Result<(usize, usize, Vec<u32>), FormatError> {
    let file = path.display().to_string();
    let img = image::open(path)
        .map_err(|e| FormatError::new(&file, format!("cannot read the label image: {e}")))?;
    let g = img.to_luma16();
    let (w, h) = (g.width() as usize, g.height() as usize);
    let scale =
        if img.color().bytes_per_pixel() == 1 || img.color() == image::ColorType::Rgb8 { 257 } else { 1 };
    let raw = g.into_raw();
    let mut out = vec![0u32; w * h];
    for r in 0..h {
        let j = h - 1 - r;
        for i in 0..w {
            out[j * w + i] = raw[r * w + i] as u32 / scale;
        }
    }
    Ok((w, h, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip_through_a_16_bit_png_top_row_first() {
        let dir = std::env::temp_dir().join(format!("stam-labels-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("l.png");
        // 3 × 2, bottom row [1, 2, 300], top row [0, 65535, 7].
        let labels = vec![1, 2, 300, 0, 65535, 7];
        write_label_png(&path, 3, 2, &labels).unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!(img.color(), image::ColorType::L16);
        let g = img.to_luma16();
        assert_eq!(g.get_pixel(1, 0).0[0], 65535, "row 0 of the image is the grid's top row");
        assert_eq!(g.get_pixel(2, 1).0[0], 300);
        assert_eq!(read_label_png(&path).unwrap(), (3, 2, labels));
        assert!(encode_label_png(1, 1, &[70000], "x.png").is_err());
        assert!(encode_label_png(2, 1, &[1], "x.png").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
