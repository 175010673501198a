//! Whole-frame times for the status bar: the last frame and the largest of the last 60.

use std::collections::VecDeque;

/// How many frames the maximum looks back over.
const WINDOW: usize = 60;

#[derive(Debug, Default)]
pub struct FrameStats {
    /// Whole-frame time of the last frame (build, tessellation, paint), ms; the UI build
    /// alone where the integration does not report it.
    pub last_ms: f32,
    /// Largest whole-frame time of the last 60 frames, ms.
    pub max_ms: f32,
    history: VecDeque<f32>,
}

impl FrameStats {
    /// A frame took `ms`.
    pub fn record(&mut self, ms: f32) {
        self.last_ms = ms;
        self.history.push_back(ms);
        if self.history.len() > WINDOW {
            self.history.pop_front();
        }
        self.max_ms = self.history.iter().copied().fold(0.0, f32::max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maximum_looks_back_over_the_last_sixty_frames() {
        let mut f = FrameStats::default();
        f.record(50.0);
        for _ in 0..WINDOW - 1 {
            f.record(2.0);
        }
        assert_eq!((f.last_ms, f.max_ms), (2.0, 50.0));
        f.record(3.0);
        assert_eq!((f.last_ms, f.max_ms), (3.0, 3.0));
    }
}
