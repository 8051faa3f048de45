//! Animated GIFs: one map panel a frame, written as the frames come (nothing is kept in
//! memory), into a temporary file renamed into place by [`Animation::finish`].

use super::{RenderError, map::draw_into, map::panel_height};
use crate::render::Panel;
use crate::world::Built;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// An animated GIF being written.
pub struct Animation {
    root: DrawingArea<BitMapBackend<'static>, Shift>,
    tmp: PathBuf,
    path: PathBuf,
    frames: usize,
}

impl Animation {
    /// Starts a GIF of panels of `built`, each frame shown `delay_ms` milliseconds.
    pub fn create(path: &Path, built: &Built, delay_ms: u32) -> Result<Self, RenderError> {
        super::font();
        let fail = |m: String| RenderError { path: path.display().to_string(), message: m };
        let name =
            path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "animation".into());
        let tmp = path.with_file_name(format!(".{name}.{}.tmp.gif", std::process::id()));
        let backend = BitMapBackend::gif(&tmp, (990, panel_height(built)), delay_ms)
            .map_err(|e| fail(e.to_string()))?;
        Ok(Self { root: backend.into_drawing_area(), tmp, path: path.to_path_buf(), frames: 0 })
    }

    /// Draws one frame.
    pub fn frame(&mut self, panel: &Panel) -> Result<(), RenderError> {
        let fail = |m: String| RenderError { path: self.path.display().to_string(), message: m };
        self.root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        draw_into(&self.root, panel).map_err(fail)?;
        self.root.present().map_err(|e| fail(e.to_string()))?;
        self.frames += 1;
        Ok(())
    }

    /// Frames drawn so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Closes the file and moves it into place.
    pub fn finish(self) -> Result<(), RenderError> {
        let Self { root, tmp, path, .. } = self;
        drop(root);
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            RenderError { path: path.display().to_string(), message: e.to_string() }
        })
    }
}
