//! A sample's way through the receiver, an orientation's (kind 1) or a
//! raw one's (kind 5): admission, its checks, the sequence window, the
//! board's own timing, and into the board's resampler (a raw one through
//! its filter first).

use core::net::SocketAddr;

use crate::live::clock::MAX_TIME_US;
use crate::math::resample::Pushed;
use crate::math::rotation::check_quat;

use super::Receiver;
use super::board::SeqCheck;
#[cfg(feature = "fusion")]
use super::raw;
#[cfg(feature = "fusion")]
use super::types::s_to_us;
use super::types::{BoardCounters, Handled, Refusal, Value, us};

impl Receiver {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sample(
        &mut self,
        i: usize,
        from: SocketAddr,
        boot: u32,
        seq: u32,
        device_time_us: u64,
        value: Value,
        now_us: u64,
    ) -> Handled {
        if let Err(r) = self.admit(i, from, boot, now_us) {
            return Handled::Refused(r);
        }
        let max_age_us = self.options.max_sample_age_s * 1e6;
        // The frames made so far span these host times.
        let emitted = self
            .first_frame_us
            .zip(self.next_frame_us.map(|t| t - 1e6 / self.options.rate_hz));
        let b = &mut self.boards[i];
        b.counters.received += 1;
        // the rate over whole seconds of arrival
        if now_us.saturating_sub(b.rate_bucket_start_us) >= 1_000_000 {
            let elapsed = now_us.saturating_sub(b.rate_bucket_start_us);
            #[allow(clippy::cast_precision_loss)]
            let rate = if elapsed < 2_000_000 {
                b.rate_bucket as f64 * 1e6 / elapsed as f64
            } else {
                0.0
            };
            b.rate_hz = rate;
            b.rate_bucket_start_us = now_us;
            b.rate_bucket = 0;
        }
        b.rate_bucket += 1;
        // one kind per boot: orientations and raw samples never mix
        if *b.kind.get_or_insert(value.kind()) != value.kind() {
            b.counters.mixed_kinds += 1;
            b.counters.lost += b.window.record_unusable(seq);
            return Handled::Refused(Refusal::MixedKinds);
        }
        let value = match value {
            Value::Quat(q) => match check_quat(q) {
                Ok(q) => Value::Quat(q),
                Err(_) => {
                    b.counters.invalid += 1;
                    b.counters.lost += b.window.record_unusable(seq);
                    return Handled::Refused(Refusal::Invalid);
                }
            },
            Value::Raw(r) if !r.is_finite() => {
                b.counters.invalid += 1;
                b.counters.lost += b.window.record_unusable(seq);
                return Handled::Refused(Refusal::Invalid);
            }
            Value::Raw(_) if cfg!(not(feature = "fusion")) => {
                b.counters.no_fusion += 1;
                b.counters.lost += b.window.record_unusable(seq);
                return Handled::Refused(Refusal::NoFusion);
            }
            raw @ Value::Raw(_) => raw,
        };
        let in_range = i64::try_from(device_time_us).is_ok_and(|d| d <= MAX_TIME_US);
        let est = b.clock.estimate().filter(|_| b.clock.is_established());
        let now = us(now_us);
        let device = us(device_time_us);
        let host = b.clock.device_to_host_us(device).unwrap_or(f64::NAN);
        // From the future (beyond the clock's bound and a millisecond), or
        // long past: a board's clock cannot say that. Checked before the
        // sequence number, so that one absurd sample cannot move the window.
        if let Some(est) = est
            && (!in_range
                || !(host <= now + est.bound_at_us(now) + 1000.0)
                || !(host >= now - max_age_us))
        {
            b.counters.bad_time += 1;
            b.counters.lost += b.window.record_unusable(seq);
            // a board's clock that says the impossible may have stepped:
            // ask at once (the spacing of requests still applies)
            b.next_sync_us = b.next_sync_us.min(now_us);
            return Handled::Refused(Refusal::BadTime);
        }
        let reordered = match b.window.check(seq) {
            SeqCheck::Duplicate => {
                b.counters.duplicates += 1;
                return Handled::Refused(Refusal::Duplicate);
            }
            SeqCheck::TooOld => {
                b.counters.too_old += 1;
                return Handled::Refused(Refusal::TooOld);
            }
            SeqCheck::New { lost, reordered } => {
                b.counters.lost += lost;
                reordered
            }
        };
        if !reordered && b.timing.sample(seq, device) {
            // A step between exchanges: the clock's window and the kept
            // samples are of another timeline. The board is out of frames
            // until its clock is established again; ask at once.
            b.counters.timing_steps += 1;
            b.counters.clock_steps += 1;
            b.clock.reset();
            b.samples.clear();
            #[cfg(feature = "fusion")]
            b.raw.forget_frames();
            b.timing.restart(seq, device);
            b.next_sync_us = b.next_sync_us.min(now_us);
        }
        b.last_sample_us = Some(now_us);
        let late = emitted.is_some_and(|(first, last)| host >= first && host < last);
        let q = match value {
            Value::Quat(q) => q,
            #[cfg(feature = "fusion")]
            Value::Raw(reading) => {
                let to_frames = est.is_some();
                let held = raw::Held {
                    seq,
                    device_us: device,
                    arrived_us: now_us,
                    reading,
                    to_frames,
                };
                if !b.raw.admit(held) {
                    b.counters.unfused += 1;
                    return Handled::Refused(Refusal::Unfused);
                }
                if !to_frames {
                    b.counters.before_sync += 1;
                } else if late {
                    b.counters.late += 1;
                }
                if reordered && to_frames {
                    b.counters.reordered += 1;
                }
                self.release_raw(i, now_us);
                return if to_frames {
                    Handled::Sample(i)
                } else {
                    Handled::Refused(Refusal::BeforeSync)
                };
            }
            #[cfg(not(feature = "fusion"))]
            Value::Raw(_) => return Handled::Refused(Refusal::NoFusion),
        };
        if est.is_none() {
            b.counters.before_sync += 1;
            return Handled::Refused(Refusal::BeforeSync);
        }
        if late {
            b.counters.late += 1;
        }
        if let Err(r) = counted(b.samples.push_unit(device, q), &mut b.counters) {
            return Handled::Refused(r);
        }
        if reordered {
            b.counters.reordered += 1;
        }
        b.note_overflow(now_us);
        Handled::Sample(i)
    }

    /// Feeds board `i`'s filter what of its raw samples has its turn at
    /// `now_us`; the fused orientations go to its resampler.
    #[cfg(feature = "fusion")]
    pub(super) fn release_raw(&mut self, i: usize, now_us: u64) {
        let hold_us = s_to_us(self.options.raw_hold_s);
        let b = &mut self.boards[i];
        if !b.raw.holds_any() {
            return;
        }
        // the median of the board's intervals, only while it is needed
        let period = b.raw.needs_rate().then(|| b.timing.period_us()).flatten();
        let (samples, counters) = (&mut b.samples, &mut b.counters);
        let tally = b.raw.release(
            now_us,
            hold_us,
            period,
            &self.options.fusion,
            b.id,
            &mut |r| {
                if !r.to_frames {
                    return;
                }
                // a refusal is counted; the sample was the filter's anyway
                let _ = counted(samples.push_unit(r.device_us, r.glob_from_sensor), counters);
            },
        );
        b.counters.filled += tally.filled;
        b.counters.fusion_restarts += tally.restarts;
        b.counters.unfused += tally.unfused;
        b.note_overflow(now_us);
    }
}

/// The resampler's answer to a push, counted in the board's reasons: the
/// refusal where it did not take the sample.
fn counted(pushed: Pushed, counters: &mut BoardCounters) -> Result<(), Refusal> {
    match pushed {
        Pushed::Accepted | Pushed::Reordered => Ok(()),
        Pushed::Duplicate => {
            counters.duplicates += 1;
            Err(Refusal::Duplicate)
        }
        Pushed::OutOfOrder => {
            counters.too_old += 1;
            Err(Refusal::TooOld)
        }
        Pushed::Invalid => {
            counters.invalid += 1;
            Err(Refusal::Invalid)
        }
    }
}
