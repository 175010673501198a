//! What a frame costs as the user waits for it, and the redraw pace that follows from it.
//!
//! eframe's own figure (`Frame::info().cpu_usage`) covers building, tessellating and
//! recording the paint but not presenting it; with a software renderer the presentation
//! is most of the frame (the rasteriser runs there). The whole frame is measured instead
//! from one frame's start to the next's when the next was asked for at once (the loop
//! did not sit idle between them): build, tessellation, rasterising and presentation.
//! Frames after an idle wait say nothing about the cost and are left out.
//!
//! The pace of the redraws the window asks for itself during runs (progress, arriving
//! results) is a multiple of that cost, so the renderer stays mostly idle and a click or a
//! keystroke waits for at most one frame before its own.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How many measured frames the figures look back over.
const WINDOW: usize = 60;
/// Samples the pace's median is taken over (the most recent).
const PACE_SAMPLES: usize = 15;
/// Intervals longer than this are waits, not frames, even when asked for at once.
const LONGEST_FRAME: Duration = Duration::from_secs(2);
/// Self-requested redraws during runs come at most once per this many frame costs.
const PACE_FACTOR: f32 = 4.0;
/// Bounds of the pace, ms: never faster than 5 redraws a second, never slower than one
/// every 1.5 s (the progress bar and the time left still move).
const PACE_MS: (f32, f32) = (200.0, 1500.0);

/// The redraw pace shared with the worker threads (which ask for redraws as results
/// arrive): the least interval between self-requested redraws, and when the last frame
/// started.
#[derive(Debug)]
pub struct Pace {
    interval_ms: AtomicU32,
    epoch: Instant,
    /// Start of the last frame, ms after `epoch`.
    last_frame_ms: AtomicU64,
}

impl Default for Pace {
    fn default() -> Self {
        Pace {
            interval_ms: AtomicU32::new(PACE_MS.0 as u32),
            epoch: Instant::now(),
            last_frame_ms: AtomicU64::new(0),
        }
    }
}

impl Pace {
    /// The least interval between self-requested redraws.
    pub fn interval(&self) -> Duration {
        Duration::from_millis(u64::from(self.interval_ms.load(Ordering::Relaxed)))
    }

    /// How long from now a redraw asked for by a worker should wait so that it comes
    /// `share` of the interval after the last frame's start (zero when that has passed):
    /// results arriving by the hundred cost one frame per interval, not one each.
    pub fn delay(&self, share: f32) -> Duration {
        let due = self.last_frame_ms.load(Ordering::Relaxed) as f64
            + f64::from(share) * self.interval().as_secs_f64() * 1e3;
        let now = self.epoch.elapsed().as_secs_f64() * 1e3;
        Duration::from_secs_f64(((due - now) / 1e3).max(0.0))
    }

    fn frame_started(&self, at: Instant) {
        let ms = at.saturating_duration_since(self.epoch).as_millis();
        self.last_frame_ms
            .store(u64::try_from(ms).unwrap_or(u64::MAX), Ordering::Relaxed);
    }
}

#[derive(Debug, Default)]
pub struct FrameStats {
    /// The last measured whole frame (start to the next start, asked for at once), ms.
    pub last_ms: f32,
    /// Largest whole frame of the last 60 measured, ms.
    pub max_ms: f32,
    /// Median whole frame of the last 15 measured, ms (0 before the first).
    pub typical_ms: f32,
    /// Building the interface alone in the last frame, ms.
    pub build_ms: f32,
    history: VecDeque<f32>,
    /// Start of the previous frame's first pass.
    prev_start: Option<Instant>,
    pub pace: Arc<Pace>,
}

impl FrameStats {
    /// A frame starts at `start`; the previous frame asked for this one at once when
    /// `back_to_back` (egui's `requested_repaint_last_pass`). Call once per frame, on the
    /// first pass.
    pub fn frame_starts(&mut self, start: Instant, back_to_back: bool) {
        self.pace.frame_started(start);
        if let Some(prev) = self.prev_start.replace(start) {
            let d = start.saturating_duration_since(prev);
            if back_to_back && d <= LONGEST_FRAME {
                self.record(d.as_secs_f32() * 1e3);
            }
        }
    }

    /// The interface of this frame took `ms` to build.
    pub fn built(&mut self, ms: f32) {
        self.build_ms = ms;
    }

    /// A whole frame took `ms`.
    pub fn record(&mut self, ms: f32) {
        self.last_ms = ms;
        self.history.push_back(ms);
        if self.history.len() > WINDOW {
            self.history.pop_front();
        }
        self.max_ms = self.history.iter().copied().fold(0.0, f32::max);
        let mut recent: Vec<f32> = self
            .history
            .iter()
            .rev()
            .take(PACE_SAMPLES)
            .copied()
            .collect();
        recent.sort_by(f32::total_cmp);
        self.typical_ms = recent[recent.len() / 2];
        let pace = (PACE_FACTOR * self.typical_ms).clamp(PACE_MS.0, PACE_MS.1);
        self.pace.interval_ms.store(pace as u32, Ordering::Relaxed);
    }

    /// Whether any whole frame has been measured.
    pub fn measured(&self) -> bool {
        !self.history.is_empty()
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

    #[test]
    fn only_frames_asked_for_at_once_are_measured_from_start_to_start() {
        let mut f = FrameStats::default();
        let t = Instant::now();
        f.frame_starts(t, false);
        // Asked for at once: 170 ms from start to start is the frame.
        f.frame_starts(t + Duration::from_millis(170), true);
        assert!((f.last_ms - 170.0).abs() < 1.0, "{}", f.last_ms);
        // After an idle wait (not asked for at once), 5 s is not a frame.
        f.frame_starts(t + Duration::from_millis(5170), false);
        assert_eq!(f.history.len(), 1);
        // Nor is a gap longer than any frame, even if asked for.
        f.frame_starts(t + Duration::from_millis(9000), true);
        assert_eq!(f.history.len(), 1);
    }

    #[test]
    fn the_pace_is_a_multiple_of_the_typical_frame_within_its_bounds() {
        let mut f = FrameStats::default();
        assert_eq!(f.pace.interval(), Duration::from_millis(200));
        for _ in 0..PACE_SAMPLES {
            f.record(170.0);
        }
        // One slow frame does not move the median.
        f.record(900.0);
        assert_eq!(f.typical_ms, 170.0);
        assert_eq!(f.pace.interval(), Duration::from_millis(680));
        for _ in 0..PACE_SAMPLES {
            f.record(5.0);
        }
        assert_eq!(f.pace.interval(), Duration::from_millis(200));
        for _ in 0..PACE_SAMPLES {
            f.record(2000.0);
        }
        assert_eq!(f.pace.interval(), Duration::from_millis(1500));
    }

    #[test]
    fn a_workers_redraw_waits_for_its_share_of_the_interval_after_the_last_frame() {
        // A window that has been open for a minute.
        let mut f = FrameStats {
            pace: Arc::new(Pace {
                epoch: Instant::now() - Duration::from_secs(60),
                ..Pace::default()
            }),
            ..FrameStats::default()
        };
        for _ in 0..PACE_SAMPLES {
            f.record(250.0);
        }
        f.frame_starts(Instant::now(), false);
        let d = f.pace.delay(1.0);
        assert!(
            d > Duration::from_millis(900) && d <= Duration::from_millis(1000),
            "{d:?}"
        );
        let half = f.pace.delay(0.5);
        assert!(half > Duration::from_millis(400) && half <= Duration::from_millis(500));
        // Long after the last frame: at once.
        f.frame_starts(Instant::now() - Duration::from_secs(3), false);
        assert_eq!(f.pace.delay(1.0), Duration::ZERO);
    }
}
