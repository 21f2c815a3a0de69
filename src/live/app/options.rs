//! How the live application runs: [`LiveOptions`].

use alloc::string::String;

use crate::body::joints::ShoulderSequence;
use crate::calib::Method;
use crate::pipeline::Heading;

use super::record::OpenRecording;

/// How the live application runs.
pub struct LiveOptions {
    /// The person presses the buttons (the page's N-pose and T-pose);
    /// else the session prompts by itself and the recording (if a path is
    /// given) starts with the application.
    pub manual: bool,
    /// The headings, as asked; `None`: decided at the calibration (through
    /// the joints where the sensors do not share a heading and send
    /// accelerations).
    pub heading: Option<Heading>,
    /// Whether the sensors send accelerations (SlimeVR's trackers do, the
    /// crate's boards of orientations do not), which the heading through
    /// the joints needs; and whether they say if they share the world's
    /// heading. Frames that carry every sensor's acceleration (the crate's
    /// raw boards) count as saying so too.
    pub accelerations: bool,
    /// The shoulders' sequence of [`LiveApp::angles`](super::LiveApp::angles).
    pub shoulder: ShoulderSequence,
    /// The calibration method; `None`: decided from the sensors, said on
    /// the page and in the terminal: [`Method::Functional`] (N-pose, then
    /// the motion) when a board says it is 6-axis (SlimeVR's sensor info),
    /// else [`Method::Robust`] (N-pose, then T-pose), going on with the
    /// functional method's motion if the arms' headings then disagree
    /// ([`SessionOptions::functional_fallback`](crate::live::session::SessionOptions::functional_fallback)).
    pub method: Option<Method>,
    /// The path to record to, if asked ([`LiveOptions::open`] opens it).
    pub record: Option<String>,
    /// How recordings are opened; `None`: recording is refused.
    pub open: Option<OpenRecording>,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            manual: false,
            heading: None,
            accelerations: false,
            shoulder: ShoulderSequence::Isb,
            method: None,
            record: None,
            open: None,
        }
    }
}

impl core::fmt::Debug for LiveOptions {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("LiveOptions")
            .field("manual", &self.manual)
            .field("heading", &self.heading)
            .field("accelerations", &self.accelerations)
            .field("shoulder", &self.shoulder)
            .field("method", &self.method)
            .field("record", &self.record)
            .field("open", &self.open.as_ref().map(|_| "..."))
            .finish()
    }
}
