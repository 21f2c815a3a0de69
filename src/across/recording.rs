//! A recording replayed into a calibrator: the recorded phases' frames
//! (and accelerations) fed in, the sensors matched by name.

use std::vec::Vec;

use crate::calib::Calibrator;
use crate::error::Error;
use crate::formats::recording::{PhaseMark, Recording};

impl Recording {
    /// Feeds the recorded phases' frames into `calibrator`: calibrate
    /// again offline. Sensors are matched by name, in whatever order each
    /// side has them. Where the recording has accelerometer readings, they
    /// go in too ([`Calibrator::push_with_acc`]), so that the world's up is
    /// checked against gravity.
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`](crate::formats::FileError::SensorsMismatch) (both lists) unless the recording has
    /// exactly the calibrator's sensors; whatever [`Calibrator::push`]
    /// refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Quat, Role, Vec3};
    /// use mimu_calib::formats::recording::{PhaseMark, Recording};
    ///
    /// let r = Recording {
    ///     sensors: vec!["pelvis".into()],
    ///     frames: (0..10).map(|k| (f64::from(k) * 0.01, vec![Quat::IDENTITY])).collect(),
    ///     phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 1.0 }],
    ///     ..Recording::default()
    /// };
    /// let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// r.replay_into(&mut cal)?;
    /// assert_eq!(cal.frames_in(Phase::NPose), 10);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn replay_into(&self, calibrator: &mut Calibrator) -> Result<(), Error> {
        self.replay_windows_into(&self.phases, calibrator)
    }

    /// [`Recording::replay_into`] with the windows `phases` instead of the
    /// recording's own.
    pub(super) fn replay_windows_into(
        &self,
        phases: &[PhaseMark],
        calibrator: &mut Calibrator,
    ) -> Result<(), Error> {
        let expected: Vec<&str> = calibrator.sensor_names().collect();
        let order = self.order_of(&expected)?;
        let (mut frame, mut acc_frame) = (Vec::with_capacity(order.len()), Vec::new());
        for mark in phases {
            let Some(phase) = mark.phase else { continue };
            calibrator.begin(phase);
            for (k, (t, recorded)) in self.frames.iter().enumerate() {
                if *t >= mark.start_s && *t < mark.end_s {
                    frame.clear();
                    frame.extend(order.iter().map(|&i| recorded[i]));
                    if let Some(acc) = self.acc.get(k) {
                        acc_frame.clear();
                        acc_frame.extend(order.iter().map(|&i| acc[i]));
                        calibrator.push_with_acc(&frame, &acc_frame)?;
                    } else {
                        calibrator.push(&frame)?;
                    }
                }
            }
        }
        Ok(())
    }
}
