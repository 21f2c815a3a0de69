//! The paper's whole live system from Rust: ten simulated boards on loopback, the host, and
//! the library's live application. `cargo run --release --example live_app` (stops 10 s after).
use std::sync::{Arc, atomic::AtomicBool};
use std::time::{Duration, Instant};

use mimu_calib::live::app::{LiveApp, LiveEvent, LiveOptions};
use mimu_calib::live::sim::{SimPerson, spawn_simulated_boards};
use mimu_calib::live::{host::Host, receiver::ReceiverOptions};
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};

fn main() -> Result<(), mimu_calib::Error> {
    let ids: Vec<u16> = (0..10).collect();
    let mut host = Host::bind("127.0.0.1:0", &ids, ReceiverOptions::default())?;
    let session = Session::generate(&SessionConfig::default());
    let (person, stop) = (
        Arc::new(SimPerson::reactive(session)),
        Arc::new(AtomicBool::new(false)),
    );
    spawn_simulated_boards(&host, &person, None, &stop)?;
    let names = SEGMENT_NAMES.map(String::from).to_vec();
    let mut app = LiveApp::new(mimu_calib::Vec3::Y, names, LiveOptions::default())?;
    let (mut frame, mut calibrated) = (host.new_frame(), None);
    while calibrated.is_none_or(|t: Instant| t.elapsed() < Duration::from_secs(10)) {
        let deadline = Instant::now() + Duration::from_millis(10);
        app.feed(&mut host, &mut frame, deadline)?;
        while let Some(event) = app.poll_event() {
            let now_us = host.now_us() as f64;
            match event {
                LiveEvent::Said(text) | LiveEvent::Printed(text) => println!("{text}"),
                LiveEvent::Prompted(phase) => person.hear(phase, now_us),
                LiveEvent::Calibrated => person.move_freely(now_us),
                _ => {}
            }
        }
        calibrated = calibrated.or(app.pipeline().map(|_| Instant::now()));
    }
    let angles = app.angles().map(|a| a.to_string());
    println!("{}", angles.unwrap_or_else(|| "no angles".into()));
    Ok(())
}
