//! `mimu vmc`: a recording replayed as VMC in real time; and the VMC
//! socket `mimu live --vmc` sends through.

use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::pipeline::Pipeline;
use mimu_calib::vmc::{CalibrationState, DEFAULT_PORT, Performer};

use crate::Failure;
use crate::calibrated::CalibratedArgs;

/// A recording as VMC, in real time: drives an avatar from a file (or
/// tests a receiver).
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: CalibratedArgs,
    /// The marionette: HOST:PORT (the port 39539 where left out).
    #[arg(long)]
    pub to: String,
    /// How fast: 1 is the recording's own time, 4 four times as fast.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
}

/// `text` as the address of a marionette: `HOST:PORT`, or `HOST` for the
/// protocol's usual port; a usage error (for `flag`) if it does not
/// resolve.
pub fn target(text: &str, flag: &str) -> Result<SocketAddr, Failure> {
    let with_port = if text
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        text.to_string()
    } else {
        format!("{text}:{DEFAULT_PORT}")
    };
    match with_port.to_socket_addrs().map(|mut a| a.next()) {
        Ok(Some(addr)) => Ok(addr),
        _ => Err(Failure::Usage(format!(
            "{flag} takes the marionette's address, such as 127.0.0.1:{DEFAULT_PORT}; \
             {text:?} does not resolve"
        ))),
    }
}

/// Where the bundles go, and what became of them: sent on a thread of
/// their own (the live loop only hands them over); a marionette that is
/// not there (ICMP unreachable) is said once, not at every frame.
pub struct Sender {
    to: SocketAddr,
    queue: Option<std::sync::mpsc::SyncSender<Vec<u8>>>,
    /// The buffers sent, back from the thread for the next bundles (no
    /// allocation once warm).
    free: std::sync::mpsc::Receiver<Vec<u8>>,
    thread: Option<std::thread::JoinHandle<(u64, u64)>>,
    /// Bundles not handed over: the sending thread was behind by more
    /// than [`QUEUED`].
    pub behind: u64,
}

/// The most bundles waiting for the sending thread (2.5 s of a ten-link
/// body at 100 Hz).
const QUEUED: usize = 256;

impl Sender {
    /// A socket for `to`, and its thread; says on start when anyone on
    /// the network can read the pose.
    pub fn open(to: SocketAddr) -> Result<Self, Failure> {
        let local = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" };
        let socket = UdpSocket::bind(local).map_err(|e| Failure::Input(format!("VMC: {e}")))?;
        if !to.ip().is_loopback() {
            eprintln!(
                "note: VMC to {to}, off this machine: the pose is sent unencrypted, and anyone \
                 on that network can read it"
            );
        }
        println!("VMC: sending to {to}");
        let (queue, bundles) = std::sync::mpsc::sync_channel::<Vec<u8>>(QUEUED);
        let (back, free) = std::sync::mpsc::channel::<Vec<u8>>();
        let thread = std::thread::spawn(move || {
            let (mut sent, mut failed, mut failing) = (0u64, 0u64, false);
            for bundle in bundles {
                match socket.send_to(&bundle, to) {
                    Ok(_) => {
                        sent += 1;
                        if failing {
                            failing = false;
                            eprintln!("VMC: sending to {to} again");
                        }
                    }
                    Err(e) => {
                        failed += 1;
                        if !failing {
                            failing = true;
                            eprintln!("VMC: cannot send to {to}: {e} (said once)");
                        }
                    }
                }
                let _ = back.send(bundle);
            }
            (sent, failed)
        });
        Ok(Self {
            to,
            queue: Some(queue),
            free,
            thread: Some(thread),
            behind: 0,
        })
    }

    /// One bundle handed to the sending thread (never blocks).
    pub fn send(&mut self, bundle: &[u8]) {
        let Some(q) = &self.queue else {
            return;
        };
        let mut b = self.free.try_recv().unwrap_or_default();
        b.clear();
        b.extend_from_slice(bundle);
        if q.try_send(b).is_err() {
            self.behind += 1;
        }
    }

    /// Every bundle handed over sent: how many went out, and how many the
    /// system refused.
    pub fn finish(mut self) -> (u64, u64) {
        self.queue = None;
        self.thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or((0, 0))
    }

    /// The marionette's address.
    pub fn to(&self) -> SocketAddr {
        self.to
    }
}

/// Replays the recording to the marionette until its end or Ctrl-C.
pub fn exec(args: &Args) -> Result<(), Failure> {
    if !(args.speed.is_finite() && args.speed > 0.0 && args.speed <= 1000.0) {
        return Err(Failure::Usage(format!(
            "--speed takes a factor above 0 (at most 1000), not {}",
            args.speed
        )));
    }
    let to = target(&args.to, "--to")?;
    let (calibration, rig, _, recording) = args.input.load()?;
    let matched = recording.matched_to(&calibration)?;
    let mut performer = Performer::new(rig.skeleton())?;
    performer.set_state(CalibrationState::Calibrated);
    let mut pipeline = Pipeline::new(calibration, rig).with_angle_set(None);
    let mut sender = Sender::open(to)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| Failure::Input(e.to_string()))?;
    let Some(&(t0, _)) = matched.frames.first() else {
        return Err(Failure::Input("the recording has no frames".into()));
    };
    let start = Instant::now();
    let mut frames = 0usize;
    for (t_s, frame) in &matched.frames {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        pipeline.push(*t_s, frame)?;
        // each frame at its own time from the start, not after the last:
        // no drift accumulates
        let due = start + Duration::from_secs_f64(((t_s - t0) / args.speed).max(0.0));
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        for bundle in performer.frame(*t_s, pipeline.body())? {
            sender.send(bundle);
        }
        frames += 1;
    }
    let elapsed_s = start.elapsed().as_secs_f64();
    let behind = sender.behind;
    let (sent, failed) = sender.finish();
    println!(
        "{frames} frames sent to {to} in {elapsed_s:.2} s ({sent} datagrams, {} not sent)",
        failed + behind
    );
    Ok(())
}
