//! What the parts that read and write (files, sockets) share of a failed
//! input or output: the [`std::io::Error`] kept ([`IoSource`]) and its
//! kind through serde.

/// The [`std::io::Error`] behind a [`FileError::Io`](crate::formats::FileError::Io)
/// or a [`LiveError::Io`](crate::live::LiveError::Io), shared so that the
/// error stays `Clone`; empty where there is none (a record the csv crate
/// could not parse, an error read back through serde).
///
/// Two compare equal whatever they hold: the errors compare by kind and
/// text.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::FileError;
///
/// let e = FileError::from(std::io::Error::other("disk on fire"));
/// let FileError::Io { source, .. } = &e else { unreachable!() };
/// assert_eq!(source.get().map(ToString::to_string).as_deref(), Some("disk on fire"));
/// ```
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
#[derive(Debug, Clone, Default)]
pub struct IoSource(Option<alloc::sync::Arc<std::io::Error>>);

#[cfg(feature = "std")]
impl IoSource {
    /// The error, where there is one.
    #[must_use]
    pub fn get(&self) -> Option<&std::io::Error> {
        self.0.as_deref()
    }

    /// The error as a [`source`](core::error::Error::source), where there
    /// is one.
    pub(crate) fn as_source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        self.get().map(|e| e as &(dyn core::error::Error + 'static))
    }

    /// `e`, kept.
    pub(crate) fn of(e: std::io::Error) -> Self {
        Self(Some(alloc::sync::Arc::new(e)))
    }
}

#[cfg(feature = "std")]
impl PartialEq for IoSource {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// [`std::io::ErrorKind`] through serde, by its name (`NotFound`); a name
/// this build does not know reads back as `Other`.
#[cfg(all(feature = "std", feature = "serde"))]
pub(crate) mod io_kind {
    use std::io::ErrorKind;

    const KINDS: &[ErrorKind] = &[
        ErrorKind::NotFound,
        ErrorKind::PermissionDenied,
        ErrorKind::ConnectionRefused,
        ErrorKind::ConnectionReset,
        ErrorKind::ConnectionAborted,
        ErrorKind::NotConnected,
        ErrorKind::AddrInUse,
        ErrorKind::AddrNotAvailable,
        ErrorKind::BrokenPipe,
        ErrorKind::AlreadyExists,
        ErrorKind::WouldBlock,
        ErrorKind::InvalidInput,
        ErrorKind::InvalidData,
        ErrorKind::TimedOut,
        ErrorKind::WriteZero,
        ErrorKind::Interrupted,
        ErrorKind::Unsupported,
        ErrorKind::UnexpectedEof,
        ErrorKind::OutOfMemory,
        ErrorKind::Other,
    ];

    pub(crate) fn serialize<S: serde::Serializer>(
        kind: &ErrorKind,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_str(&format_args!("{kind:?}"))
    }

    pub(crate) fn deserialize<'de, D: serde::Deserializer<'de>>(
        d: D,
    ) -> Result<ErrorKind, D::Error> {
        let name: std::string::String = serde::Deserialize::deserialize(d)?;
        Ok(KINDS
            .iter()
            .copied()
            .find(|k| std::format!("{k:?}") == name)
            .unwrap_or(ErrorKind::Other))
    }
}
