//! The UDP host (feature `std`): a thin wrapper that feeds a receiver
//! (the crate's own [`Receiver`], or SlimeVR's
//! [`SlimeReceiver`]) from a socket
//! and the system's monotonic clock, and sends what it asks to send. All
//! the logic, and every test of a fault, is in the receiver; what the host
//! needs of one is the [`Protocol`] trait.
//!
//! Host times are microseconds since the [`Host`] was made. An interrupted
//! system call (EINTR, as a Ctrl-C handler causes) is retried, never an
//! error; so are the transient errors a UDP socket reports for other
//! peers (a refused or reset connection, no buffer space).
//!
//! **Arrival times.** A thread of the host's own receives every datagram
//! and stamps it the moment it comes, into a queue the host's
//! [`poll_until`](Host::poll_until) drains: SlimeVR's values are stamped
//! by their arrival (its packets carry no time), and a loop busy with the
//! page or a fit must not move them. Read in the loop itself, a 100 Hz
//! tracker's samples came in pairs 1 us apart, then 20 ms of nothing. The
//! buffers are reused: no allocation per datagram.

use std::boxed::Box;
use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver as Queue, RecvTimeoutError, SyncSender, TryRecvError};
use std::time::{Duration, Instant};

use crate::live::LiveError;
use crate::live::receiver::{BoardStatus, Frame, Receiver, ReceiverOptions, Transmit};
use crate::live::slimevr::{ImuId, SlimeOptions, SlimeReceiver};
#[cfg(feature = "auth")]
use crate::live::wire::Key;
use crate::live::wire::MAX_PACKET;

/// Whether a socket error is one to retry or ignore rather than report.
fn transient(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::Interrupted
            | ErrorKind::WouldBlock
            | ErrorKind::TimedOut
            | ErrorKind::ConnectionRefused
            | ErrorKind::ConnectionReset
    ) || e.raw_os_error() == Some(105) // ENOBUFS on Linux
}

/// Reads a key file: the key's raw bytes (`head -c 32 /dev/urandom >
/// mimu.key` makes one), at least [`Key::MIN_LEN`] of them.
///
/// # Errors
///
/// [`LiveError::BadKey`] for a file that cannot be read or is too short.
///
/// # Example
///
/// ```
/// use mimu_calib::live::host::read_key_file;
///
/// let path = std::env::temp_dir().join(format!("mimu-key-doc-{}", std::process::id()));
/// std::fs::write(&path, [7u8; 32]).expect("written");
/// let key = read_key_file(&path)?;
/// # let _ = key; let _ = std::fs::remove_file(&path);
/// assert!(read_key_file("no such file").is_err());
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[cfg(feature = "auth")]
#[cfg_attr(docsrs, doc(cfg(feature = "auth")))]
pub fn read_key_file(path: impl AsRef<std::path::Path>) -> Result<Key, LiveError> {
    let path = path.as_ref();
    let bad = |reason: std::string::String| LiveError::BadKey { reason };
    let bytes = std::fs::read(path).map_err(|e| bad(std::format!("{}: {e}", path.display())))?;
    Key::new(&bytes).map_err(|_| {
        bad(std::format!(
            "{}: {} bytes, a key has at least {}",
            path.display(),
            bytes.len(),
            Key::MIN_LEN
        ))
    })
}

/// What a [`Host`] needs of a sans-IO receiver: datagrams in, packets to
/// send, frames and each sensor's status out. Implemented by the crate's
/// [`Receiver`] and by SlimeVR's
/// [`SlimeReceiver`].
pub trait Protocol {
    /// The largest datagram the protocol takes (the host's buffer).
    const MAX_DATAGRAM: usize;
    /// Handles one datagram received at host time `now_us`.
    fn handle_datagram(&mut self, bytes: &[u8], from: SocketAddr, now_us: u64);
    /// The next packet to send into `buf`, if one is due at `now_us`.
    fn poll_transmit(&mut self, now_us: u64, buf: &mut [u8]) -> Option<Transmit>;
    /// When the next packet is due, host microseconds.
    fn transmit_due_us(&self) -> Option<u64>;
    /// The next frame, if one is due at `now_us`.
    fn next_frame(&mut self, now_us: u64, frame: &mut Frame) -> bool;
    /// A frame of the right size.
    fn new_frame(&self) -> Frame;
    /// Sensor `index`'s status at `now_us`, in the crate's receiver's
    /// terms.
    ///
    /// # Errors
    ///
    /// [`LiveError::NoSuchSensor`].
    fn board_status(&self, index: usize, now_us: u64) -> Result<BoardStatus, LiveError>;

    /// Whether sensor `index` reports in a heading it shares with the
    /// others (a 9-axis fusion's magnetic north), where the protocol
    /// says: `Some(false)` for a 6-axis IMU, whose heading is its own.
    /// `None` where it is not said (the crate's own wire format, old
    /// SlimeVR firmware).
    fn heading_shared(&self, index: usize, now_us: u64) -> Option<bool> {
        let _ = (index, now_us);
        None
    }
}

impl Protocol for Receiver {
    const MAX_DATAGRAM: usize = MAX_PACKET;

    fn handle_datagram(&mut self, bytes: &[u8], from: SocketAddr, now_us: u64) {
        self.handle(bytes, from, now_us);
    }

    fn poll_transmit(&mut self, now_us: u64, buf: &mut [u8]) -> Option<Transmit> {
        Receiver::poll_transmit(self, now_us, buf)
    }

    fn transmit_due_us(&self) -> Option<u64> {
        Receiver::transmit_due_us(self)
    }

    fn next_frame(&mut self, now_us: u64, frame: &mut Frame) -> bool {
        Receiver::next_frame(self, now_us, frame)
    }

    fn new_frame(&self) -> Frame {
        Receiver::new_frame(self)
    }

    fn board_status(&self, index: usize, now_us: u64) -> Result<BoardStatus, LiveError> {
        self.status(index, now_us)
    }

    fn heading_shared(&self, index: usize, _now_us: u64) -> Option<bool> {
        Receiver::heading_shared(self, index)
    }
}

impl Protocol for SlimeReceiver {
    const MAX_DATAGRAM: usize = crate::live::slimevr::packet::MAX_DATAGRAM;

    fn handle_datagram(&mut self, bytes: &[u8], from: SocketAddr, now_us: u64) {
        self.handle(bytes, from, now_us);
    }

    fn poll_transmit(&mut self, now_us: u64, buf: &mut [u8]) -> Option<Transmit> {
        SlimeReceiver::poll_transmit(self, now_us, buf)
    }

    fn transmit_due_us(&self) -> Option<u64> {
        self.poll_timeout()
    }

    fn next_frame(&mut self, now_us: u64, frame: &mut Frame) -> bool {
        SlimeReceiver::next_frame(self, now_us, frame)
    }

    fn new_frame(&self) -> Frame {
        SlimeReceiver::new_frame(self)
    }

    /// An IMU's status as a board's: `board` is its index, `received` its
    /// rotations, `lost` its tracker's packets lost (gaps in their
    /// numbers), `invalid`, `source_refused` and `reboots` as counted,
    /// `late` the packets refused for their numbers, `requests_sent` and
    /// `exchanges` the pings and their echoes, `clock_bound_us` its
    /// values' time bound; no boot id.
    fn board_status(&self, index: usize, now_us: u64) -> Result<BoardStatus, LiveError> {
        let s = self.status(index, now_us)?;
        let counters = crate::live::receiver::BoardCounters {
            received: s.counters.rotations,
            invalid: s.counters.invalid,
            source_refused: s.counters.source_refused,
            reboots: s.counters.reboots,
            late: s.counters.out_of_order,
            lost: s.counters.lost_packets,
            requests_sent: s.counters.pings,
            exchanges: s.counters.pongs,
            ..crate::live::receiver::BoardCounters::default()
        };
        Ok(BoardStatus {
            board: u16::try_from(index).unwrap_or(u16::MAX),
            state: s.state,
            counters,
            rate_hz: s.rate_hz,
            age_s: s.age_s,
            clock_bound_us: s.time_bound_us,
            source: s.source,
            boot: None,
        })
    }

    fn heading_shared(&self, index: usize, now_us: u64) -> Option<bool> {
        self.status(index, now_us).ok().and_then(|s| s.magnetometer)
    }
}

/// The largest datagram the stamping thread takes (more than any
/// protocol's, so that an oversized one shows as one).
const BUF: usize = 2048;

/// Buffers in flight between the stamping thread and the host (2 MB): a
/// second of ten trackers at 100 Hz, a tenth of a second of a hundred.
const BUFFERS: usize = 1024;

/// One datagram as the stamping thread received it: its bytes (in a
/// reused buffer), length, source and arrival (host microseconds); or the
/// socket's lasting error.
type Stamped = Result<(Box<[u8; BUF]>, usize, SocketAddr, u64), std::io::Error>;

/// The stamping thread's end: datagrams in, emptied buffers back, and the
/// flag that stops it.
struct Arrivals {
    queue: Queue<Stamped>,
    empty: SyncSender<Box<[u8; BUF]>>,
    stop: Arc<AtomicBool>,
    /// Datagrams dropped for want of a buffer (the host far behind).
    dropped: Arc<AtomicU64>,
}

impl Drop for Arrivals {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

/// Starts the stamping thread on a clone of `socket`, its clock `epoch`.
fn stamp_arrivals(socket: &UdpSocket, epoch: Instant) -> Result<Arrivals, LiveError> {
    let reader = socket
        .try_clone()
        .map_err(|e| LiveError::io("clone the socket", e))?;
    reader
        .set_read_timeout(Some(Duration::from_millis(50)))
        .map_err(|e| LiveError::io("set the receive timeout", e))?;
    let (full_tx, queue) = std::sync::mpsc::sync_channel::<Stamped>(BUFFERS);
    let (empty, empty_rx) = std::sync::mpsc::sync_channel::<Box<[u8; BUF]>>(BUFFERS);
    for _ in 0..BUFFERS {
        let _ = empty.try_send(Box::new([0u8; BUF]));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let dropped = Arc::new(AtomicU64::new(0));
    let (stop_t, dropped_t) = (Arc::clone(&stop), Arc::clone(&dropped));
    std::thread::Builder::new()
        .name("mimu-host-receive".into())
        .spawn(move || {
            let mut spare: Option<Box<[u8; BUF]>> = None;
            while !stop_t.load(Ordering::SeqCst) {
                let mut buf = match spare.take().map_or_else(|| empty_rx.try_recv(), Ok) {
                    Ok(b) => b,
                    Err(TryRecvError::Empty) => {
                        // the host is far behind: this datagram is dropped
                        let mut scratch = [0u8; BUF];
                        if reader.recv_from(&mut scratch).is_ok() {
                            dropped_t.fetch_add(1, Ordering::Relaxed);
                        }
                        continue;
                    }
                    Err(TryRecvError::Disconnected) => return,
                };
                match reader.recv_from(&mut buf[..]) {
                    Ok((n, from)) => {
                        let at = u64::try_from(epoch.elapsed().as_micros()).unwrap_or(u64::MAX);
                        if full_tx.send(Ok((buf, n, from, at))).is_err() {
                            return;
                        }
                    }
                    Err(e) if transient(&e) => spare = Some(buf),
                    Err(e) => {
                        let _ = full_tx.send(Err(e));
                        return;
                    }
                }
            }
        })
        .map_err(|e| LiveError::io("start the receiving thread", e))?;
    Ok(Arrivals {
        queue,
        empty,
        stop,
        dropped,
    })
}

/// The host side: a UDP socket and a receiver ([`Receiver`] unless said).
pub struct Host<R: Protocol = Receiver> {
    socket: UdpSocket,
    epoch: Instant,
    receiver: R,
    arrivals: Arrivals,
    /// Datagrams that could not be sent (a transient socket error).
    pub send_errors: u64,
}

impl Host {
    /// A host listening on `addr` (for example `127.0.0.1:5555`, the
    /// paper's port, on loopback; `0.0.0.0:5555` for real boards), for the
    /// boards `board_ids` in frame order.
    ///
    /// # Errors
    ///
    /// [`LiveError::Io`] if the socket cannot be bound; whatever
    /// [`Receiver::new`] refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::host::Host;
    /// use mimu_calib::live::receiver::ReceiverOptions;
    ///
    /// let host = Host::bind("127.0.0.1:0", &[0, 1, 2], ReceiverOptions::default())?;
    /// assert!(host.local_addr()?.ip().is_loopback());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn bind(
        addr: &str,
        board_ids: &[u16],
        options: ReceiverOptions,
    ) -> Result<Self, LiveError> {
        Self::with_receiver(addr, Receiver::new(board_ids, options)?)
    }
}

impl Host<SlimeReceiver> {
    /// A host for SlimeVR trackers listening on `addr` (`0.0.0.0:6969`,
    /// SlimeVR's port, for real trackers), for the IMUs `imus` in frame
    /// order.
    ///
    /// # Errors
    ///
    /// [`LiveError::Io`] if the socket
    /// cannot be bound; whatever
    /// [`SlimeReceiver::new`](crate::live::slimevr::SlimeReceiver::new)
    /// refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::host::Host;
    /// use mimu_calib::live::slimevr::{ImuId, SlimeOptions};
    ///
    /// let imu = ImuId { mac: "aa:bb:cc:00:00:01".parse()?, sensor: 0 };
    /// let host = Host::bind_slimevr("127.0.0.1:0", &[imu], SlimeOptions::default())?;
    /// assert!(host.local_addr()?.ip().is_loopback());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn bind_slimevr(
        addr: &str,
        imus: &[ImuId],
        options: SlimeOptions,
    ) -> Result<Self, LiveError> {
        Self::with_receiver(addr, SlimeReceiver::new(imus, options)?)
    }

    /// A host that answers every SlimeVR tracker, for discovery
    /// ([`SlimeReceiver::discover`](crate::live::slimevr::SlimeReceiver::discover)).
    ///
    /// # Errors
    ///
    /// As [`Host::bind_slimevr`].
    pub fn discover_slimevr(addr: &str, options: SlimeOptions) -> Result<Self, LiveError> {
        Self::with_receiver(addr, SlimeReceiver::discover(options)?)
    }
}

impl<R: Protocol> Host<R> {
    /// A host over `receiver`, listening on `addr`.
    ///
    /// # Errors
    ///
    /// [`LiveError::Io`] if the socket cannot be bound.
    pub fn with_receiver(addr: &str, receiver: R) -> Result<Self, LiveError> {
        let socket =
            UdpSocket::bind(addr).map_err(|e| LiveError::io(&std::format!("bind {addr}"), e))?;
        let epoch = Instant::now();
        let arrivals = stamp_arrivals(&socket, epoch)?;
        Ok(Self {
            socket,
            epoch,
            receiver,
            arrivals,
            send_errors: 0,
        })
    }

    /// The address the host listens on.
    ///
    /// # Errors
    ///
    /// [`LiveError::Io`].
    ///
    /// # Example
    ///
    /// See [`Host::bind`].
    pub fn local_addr(&self) -> Result<SocketAddr, LiveError> {
        self.socket
            .local_addr()
            .map_err(|e| LiveError::io("local address", e))
    }

    /// The host clock, microseconds since the host was made.
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::live::{host::Host, receiver::ReceiverOptions};
    /// # let host = Host::bind("127.0.0.1:0", &[0], ReceiverOptions::default())?;
    /// assert!(host.now_us() < 60_000_000);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn now_us(&self) -> u64 {
        u64::try_from(self.epoch.elapsed().as_micros()).unwrap_or(u64::MAX)
    }

    /// The instant the host clock counts from.
    #[must_use]
    pub fn epoch(&self) -> Instant {
        self.epoch
    }

    /// The receiver inside.
    #[must_use]
    pub fn receiver(&self) -> &R {
        &self.receiver
    }

    /// Sends every packet the receiver has due.
    fn transmit(&mut self) {
        let mut out = [0u8; 2048];
        while let Some(t) = self.receiver.poll_transmit(self.now_us(), &mut out) {
            loop {
                match self.socket.send_to(&out[..t.len], t.to) {
                    Ok(_) => break,
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(_) => {
                        self.send_errors += 1;
                        break;
                    }
                }
            }
        }
    }

    /// Receives and handles packets until `deadline`, sending the clock
    /// requests that come due on the way.
    ///
    /// # Errors
    ///
    /// [`LiveError::Io`] if the socket fails for good (a bad packet is counted
    /// by the receiver, an interrupted call is retried, a transient error
    /// is passed over).
    ///
    /// # Example
    ///
    /// ```
    /// use std::time::{Duration, Instant};
    /// # use mimu_calib::live::{host::Host, receiver::ReceiverOptions};
    /// # let mut host = Host::bind("127.0.0.1:0", &[0], ReceiverOptions::default())?;
    /// host.poll_until(Instant::now() + Duration::from_millis(5))?; // nobody sends: returns on time
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn poll_until(&mut self, deadline: Instant) -> Result<(), LiveError> {
        // one byte more than any protocol takes, so that an oversized
        // datagram shows as one
        let max = (R::MAX_DATAGRAM + 1).min(BUF);
        loop {
            self.transmit();
            let now = Instant::now();
            if now >= deadline {
                return Ok(());
            }
            let mut wait = deadline - now;
            if let Some(due) = self.receiver.transmit_due_us() {
                let due = Duration::from_micros(due.saturating_sub(self.now_us()));
                wait = wait.min(due);
            }
            let wait = wait.max(Duration::from_micros(100));
            // A burst of datagrams is taken at once (up to 64, or until a
            // request is due), before the timers are looked at again; each
            // at its arrival's stamp.
            let mut next = self.arrivals.queue.recv_timeout(wait);
            for _ in 0..64 {
                match next {
                    Ok(Ok((buf, n, from, at))) => {
                        self.receiver.handle_datagram(&buf[..n.min(max)], from, at);
                        let _ = self.arrivals.empty.try_send(buf);
                        if self
                            .receiver
                            .transmit_due_us()
                            .is_some_and(|due| due <= self.now_us())
                        {
                            break;
                        }
                    }
                    Ok(Err(e)) => return Err(LiveError::io("receive", e)),
                    Err(RecvTimeoutError::Timeout) => break,
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(LiveError::io(
                            "receive",
                            std::io::Error::other("the receiving thread stopped"),
                        ));
                    }
                }
                next = self.arrivals.queue.try_recv().map_err(|e| match e {
                    TryRecvError::Empty => RecvTimeoutError::Timeout,
                    TryRecvError::Disconnected => RecvTimeoutError::Disconnected,
                });
            }
        }
    }

    /// Datagrams dropped because the host fell behind the stamping thread
    /// by every buffer in flight (1024 datagrams).
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::live::{host::Host, receiver::ReceiverOptions};
    /// # let host = Host::bind("127.0.0.1:0", &[0], ReceiverOptions::default())?;
    /// assert_eq!(host.dropped_datagrams(), 0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn dropped_datagrams(&self) -> u64 {
        self.arrivals.dropped.load(Ordering::Relaxed)
    }

    /// The next assembled frame, if one is due now; see
    /// [`Receiver::next_frame`].
    pub fn next_frame(&mut self, frame: &mut Frame) -> bool {
        let now = self.now_us();
        self.receiver.next_frame(now, frame)
    }

    /// An empty frame of the right size.
    #[must_use]
    pub fn new_frame(&self) -> Frame {
        self.receiver.new_frame()
    }

    /// Board `index`'s status now.
    ///
    /// # Errors
    ///
    /// [`LiveError::NoSuchSensor`].
    pub fn status(&self, index: usize) -> Result<BoardStatus, LiveError> {
        self.receiver.board_status(index, self.now_us())
    }

    /// Whether sensor `index` shares its heading with the others, where
    /// the protocol says ([`Protocol::heading_shared`]).
    #[must_use]
    pub fn heading_shared(&self, index: usize) -> Option<bool> {
        self.receiver.heading_shared(index, self.now_us())
    }
}
