//! The UDP host (feature `std`): a thin wrapper that feeds a
//! [`Receiver`] from a socket and the system's monotonic clock, and sends
//! what it asks to send. All the logic, and every test of a fault, is in
//! the receiver.
//!
//! Host times are microseconds since the [`Host`] was made. An interrupted
//! system call (EINTR, as a Ctrl-C handler causes) is retried, never an
//! error; so are the transient errors a UDP socket reports for other
//! peers (a refused or reset connection, no buffer space).

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use crate::error::Error;
#[cfg(feature = "auth")]
use crate::live::LiveError;
use crate::live::receiver::{BoardStatus, Frame, Receiver, ReceiverOptions};
#[cfg(feature = "auth")]
use crate::live::wire::Key;
use crate::live::wire::MAX_PACKET;

fn io(e: std::io::Error) -> Error {
    Error::File(crate::formats::FileError::from(e))
}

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
/// [`LiveError::BadKey`] (inside [`Error::Live`]) for a file that cannot be
/// read or is too short.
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
pub fn read_key_file(path: impl AsRef<std::path::Path>) -> Result<Key, Error> {
    let path = path.as_ref();
    let bad = |reason: std::string::String| Error::Live(LiveError::BadKey { reason });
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

/// The host side: a UDP socket and a [`Receiver`].
pub struct Host {
    socket: UdpSocket,
    epoch: Instant,
    receiver: Receiver,
    timeout: Option<Duration>,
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
    /// [`FileError::Io`](crate::formats::FileError::Io) if the socket cannot be bound; whatever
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
    pub fn bind(addr: &str, board_ids: &[u16], options: ReceiverOptions) -> Result<Self, Error> {
        let receiver = Receiver::new(board_ids, options)?;
        let socket = UdpSocket::bind(addr).map_err(io)?;
        Ok(Self {
            socket,
            epoch: Instant::now(),
            receiver,
            timeout: None,
            send_errors: 0,
        })
    }

    /// The address the host listens on.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`](crate::formats::FileError::Io).
    ///
    /// # Example
    ///
    /// See [`Host::bind`].
    pub fn local_addr(&self) -> Result<SocketAddr, Error> {
        self.socket.local_addr().map_err(io)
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
    pub fn receiver(&self) -> &Receiver {
        &self.receiver
    }

    /// Sends every packet the receiver has due.
    fn transmit(&mut self) {
        let mut out = [0u8; MAX_PACKET];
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
    /// [`FileError::Io`](crate::formats::FileError::Io) if the socket fails for good (a bad packet is counted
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
    pub fn poll_until(&mut self, deadline: Instant) -> Result<(), Error> {
        let mut buf = [0u8; MAX_PACKET + 1];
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
            // one system call fewer per datagram: the timeout is set only
            // when it changes by more than half a millisecond
            if self
                .timeout
                .is_none_or(|t| t.abs_diff(wait) > Duration::from_micros(500))
            {
                self.socket.set_read_timeout(Some(wait)).map_err(io)?;
                self.timeout = Some(wait);
            }
            // A burst of datagrams is taken at once (up to 64, or until the
            // deadline or a due request), before the timers are looked at
            // again.
            for _ in 0..64 {
                match self.socket.recv_from(&mut buf) {
                    Ok((n, from)) => {
                        let now_us = self.now_us();
                        self.receiver.handle(&buf[..n], from, now_us);
                        if self
                            .receiver
                            .transmit_due_us()
                            .is_some_and(|due| due <= now_us)
                        {
                            break;
                        }
                    }
                    Err(e) if transient(&e) => break,
                    Err(e) => return Err(io(e)),
                }
            }
        }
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
    /// [`LiveError::NoSuchSensor`] (inside [`Error::Live`]).
    pub fn status(&self, index: usize) -> Result<BoardStatus, Error> {
        Ok(self.receiver.status(index, self.now_us())?)
    }
}
