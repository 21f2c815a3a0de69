//! One file per calibration method, each owning its `finish`: add a
//! method by adding a file here and a [`Method`](crate::Method) variant;
//! [`Calibrator::finish`](crate::Calibrator::finish) dispatches on it.

mod paper;
mod robust;
mod r#static;
