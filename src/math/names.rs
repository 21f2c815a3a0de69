//! The names a shell parses (`--shoulder zxy`, `names="opensim"`): one
//! table per option, read by its type's `FromStr` and listed in its
//! `NAMES`, so that the program and the Python package spell, accept and
//! refuse the same words.

use alloc::string::String;
use core::fmt;

/// A name that is none of an option's: which option, what was given, and
/// what it takes.
///
/// # Example
///
/// ```
/// use mimu_calib::joints::ShoulderSequence;
///
/// let e = "yxy".parse::<ShoulderSequence>().unwrap_err();
/// assert_eq!(e.to_string(), "shoulder takes isb, xzy or zxy, not \"yxy\"");
/// assert_eq!((e.what, e.known), ("shoulder", ShoulderSequence::NAMES.as_slice()));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct UnknownName {
    /// The option, as its shells call it (`shoulder`, `pronation`).
    pub what: &'static str,
    /// What was given.
    pub name: String,
    /// Every name it takes.
    pub known: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} takes ", self.what)?;
        for (i, n) in self.known.iter().enumerate() {
            match i {
                0 => {}
                _ if i + 1 == self.known.len() => f.write_str(" or ")?,
                _ => f.write_str(", ")?,
            }
            f.write_str(n)?;
        }
        write!(f, ", not {:?}", self.name)
    }
}

impl core::error::Error for UnknownName {}

/// The value of `text` in `table` (`(name, value)`, the names in
/// `known`'s order, aliases after them), case and surrounding blanks
/// ignored.
pub(crate) fn parse<T: Copy>(
    text: &str,
    what: &'static str,
    known: &'static [&'static str],
    table: &[(&str, T)],
) -> Result<T, UnknownName> {
    let wanted = text.trim();
    table
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(wanted))
        .map(|(_, v)| *v)
        .ok_or_else(|| UnknownName {
            what,
            name: String::from(wanted),
            known,
        })
}
