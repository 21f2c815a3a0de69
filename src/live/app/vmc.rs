//! The live application's VMC output ([`LiveApp::enable_vmc`](super::LiveApp::enable_vmc)):
//! a performer fed every frame once calibrated, and the state alone before;
//! the bundles kept for the shell to send.

use alloc::collections::VecDeque;
use alloc::vec::Vec;

use crate::body::skeleton::{Skeleton, SkeletonPose};
use crate::vmc::{CalibrationState, Performer, VmcError};

/// The most bundles kept for the shell (a quarter of a second of a full
/// body at 100 Hz); older ones are dropped: a pose late is a pose wrong.
const MAX_KEPT: usize = 50;

/// The performer and its bundles.
#[derive(Debug)]
pub(super) struct VmcOut {
    performer: Performer,
    /// The segments of the skeleton the performer was made for.
    segments: usize,
    out: VecDeque<Vec<u8>>,
    /// Buffers sent, for the next bundles (no allocation once warm).
    free: Vec<Vec<u8>>,
    dropped: u64,
}

impl VmcOut {
    /// For `skeleton` (the ten-link model's until the calibration gives
    /// the pipeline's).
    pub(super) fn new(skeleton: &Skeleton) -> Result<Self, VmcError> {
        Ok(Self {
            performer: Performer::new(skeleton)?,
            segments: skeleton.segments().len(),
            out: VecDeque::new(),
            free: Vec::new(),
            dropped: 0,
        })
    }

    /// A calibrated frame: its body, as the pipeline solved it.
    pub(super) fn frame(&mut self, t_s: f64, skeleton: &Skeleton, body: &SkeletonPose) {
        if skeleton.segments().len() != self.segments
            && let Ok(p) = Performer::new(skeleton)
        {
            self.performer = p;
            self.segments = skeleton.segments().len();
        }
        self.performer.set_state(CalibrationState::Calibrated);
        // the pipeline's body is of its own skeleton: the performer, made
        // for it, takes it
        if let Ok(bundles) = self.performer.frame(t_s, body) {
            for b in bundles {
                keep(&mut self.out, &mut self.free, &mut self.dropped, b);
            }
        }
    }

    /// No pose (before the calibration, or between frames): the state of
    /// `stage` alone, once a second.
    pub(super) fn idle(&mut self, now_s: f64, stage: &str) {
        let state = CalibrationState::for_stage(stage);
        if state == CalibrationState::Calibrated {
            return;
        }
        self.performer.set_state(state);
        if let Some(b) = self.performer.status(now_s) {
            keep(&mut self.out, &mut self.free, &mut self.dropped, b);
        }
    }

    /// Every bundle kept, to `send`, oldest first.
    pub(super) fn drain(&mut self, mut send: impl FnMut(&[u8])) {
        while let Some(b) = self.out.pop_front() {
            send(&b);
            self.free.push(b);
        }
    }

    /// The bundles dropped because the shell did not take them in time.
    pub(super) fn dropped(&self) -> u64 {
        self.dropped
    }
}

/// `bundle` kept (in a buffer of `free` where there is one), the oldest
/// dropped (and counted) past [`MAX_KEPT`].
fn keep(out: &mut VecDeque<Vec<u8>>, free: &mut Vec<Vec<u8>>, dropped: &mut u64, bundle: &[u8]) {
    if out.len() >= MAX_KEPT
        && let Some(old) = out.pop_front()
    {
        free.push(old);
        *dropped += 1;
    }
    let mut b = free.pop().unwrap_or_default();
    b.clear();
    b.extend_from_slice(bundle);
    out.push_back(b);
}
