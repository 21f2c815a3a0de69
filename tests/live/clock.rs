//! Clock synchronisation: refusals of impossible and overflowing
//! timestamps, step detection, and the honesty of the bound under steps,
//! asymmetric delays, spikes and 100 ppm of drift.

use mimu_calib::live::LiveError;
use mimu_calib::live::clock::{ClockSync, Exchange, ExchangeFault, MAX_TIME_US, Update};
use proptest::prelude::*;

#[test]
fn impossible_and_overflowing_exchanges_are_refused_and_change_nothing() {
    let mut sync: ClockSync<4> = ClockSync::new();
    let ok = Exchange {
        host_send_us: 0,
        device_receive_us: 10,
        device_send_us: 20,
        host_receive_us: 40,
    };
    assert_eq!(sync.push(ok), Ok(Update::Kept));
    let before = sync.estimate();
    for (bad, fault) in [
        (
            Exchange {
                host_receive_us: -1,
                ..ok
            },
            ExchangeFault::OutOfRange,
        ),
        (
            Exchange {
                host_send_us: 50,
                ..ok
            },
            ExchangeFault::ResponseBeforeRequest,
        ),
        (
            Exchange {
                device_send_us: 5,
                ..ok
            },
            ExchangeFault::AnsweredBeforeReceived,
        ),
        (
            Exchange {
                device_send_us: 100,
                ..ok
            },
            ExchangeFault::NegativeDelay,
        ),
        (
            Exchange {
                host_receive_us: 2_000_000,
                ..ok
            },
            ExchangeFault::RoundTripTooLong,
        ),
        // the probe's overflows: t1 = 2^63 panicked a debug build, and
        // t2 = i64::MIN, t3 = i64::MAX gave an offset of 9.2e18 us
        (
            Exchange {
                host_send_us: i64::MAX,
                ..ok
            },
            ExchangeFault::OutOfRange,
        ),
        (
            Exchange {
                device_receive_us: i64::MIN,
                device_send_us: i64::MAX,
                ..ok
            },
            ExchangeFault::OutOfRange,
        ),
        (
            Exchange {
                device_send_us: MAX_TIME_US + 1,
                ..ok
            },
            ExchangeFault::OutOfRange,
        ),
    ] {
        assert_eq!(
            sync.push(bad),
            Err(LiveError::BadExchange { fault }),
            "{bad:?}"
        );
    }
    assert_eq!(sync.estimate(), before);
    let est = sync.estimate().expect("one exchange");
    assert_eq!((est.offset_us, est.bound_us, est.trusted), (-5.0, 15.0, 1));
    assert!((est.drift_bound_ppm - 500.0).abs() < 1e-9); // the prior, until the drift is fitted
}

#[test]
fn a_reset_board_is_a_step_that_clears_the_filter_until_confirmed() {
    let mut sync: ClockSync = ClockSync::new();
    let e = |t: i64, offset: i64| Exchange {
        host_send_us: t,
        device_receive_us: t + offset + 100,
        device_send_us: t + offset + 120,
        host_receive_us: t + 220,
    };
    for k in 0..20 {
        assert_eq!(sync.push(e(k * 200_000, 3_600_000_000)), Ok(Update::Kept));
    }
    assert!(sync.is_established());
    // the board resets: its clock starts again from 0 (the probe's 5.6e8 us
    // error against a claimed 417 us)
    assert_eq!(sync.push(e(4_000_000, -4_000_000 + 50)), Ok(Update::Step));
    assert!(!sync.is_established());
    let est = sync.estimate().expect("the new filter's first exchange");
    assert!((est.offset_us - (-4_000_000.0 + 50.0)).abs() <= est.bound_us);
    assert!(est.drift_ppm.abs() < 1e-12); // the old drift is forgotten too
    assert_eq!(sync.push(e(4_200_000, -4_000_000 + 50)), Ok(Update::Kept));
    assert!(sync.is_established());
    assert_eq!(sync.steps(), 1);
}

#[test]
fn round_trips_all_alike_still_fit_the_drift() {
    // the shortest quarter of round trips, all equal, may be neighbours in
    // time: the drift is then fitted to every exchange
    let mut sync: ClockSync = ClockSync::new();
    let drift = 50e-6;
    for k in 0..20i64 {
        let t = k * 200_000;
        let board = |h: i64| h + 7_000_000 + (h as f64 * drift).round() as i64;
        sync.push(Exchange {
            host_send_us: t,
            device_receive_us: board(t + 300),
            device_send_us: board(t + 320),
            host_receive_us: t + 620,
        })
        .expect("possible");
    }
    let est = sync.estimate().expect("exchanges");
    assert!(est.drift_bound_ppm < 500.0, "{est:?}");
    assert!(
        (est.drift_ppm - 50.0).abs() <= est.drift_bound_ppm,
        "{est:?}"
    );
    assert_eq!(est.trusted, 20);
}

/// A deterministic xorshift, only for the test's link jitter.
struct Jitter(u64);
impl Jitter {
    fn next_unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Exponential with the given mean: network queueing.
    fn exp(&mut self, mean: f64) -> f64 {
        -mean * (1.0 - self.next_unit()).ln()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// true error <= reported bound, after every exchange and at every time
    /// until the next one, for a board with an offset, up to +-100 ppm of
    /// drift, an asymmetric link (2 ms out, 0.5 ms back, exponential jitter
    /// of 0.05 to 2 ms mean each way), occasional 50 ms spikes one way, and
    /// up to two steps of its clock (a reset to near 1 s, a jump of up to
    /// +-10 s, or one of up to +-5 ms, too small to be seen as a step).
    /// Between a step and the next exchange that is not an outlier (a spike
    /// is one) no estimate can know of it: the receiver sees such steps in
    /// its boards' sample times instead (tests/live/receiver.rs); from
    /// that exchange on the bound holds, hidden steps and spikes included.
    #[test]
    fn true_clock_error_never_exceeds_the_reported_bound(
        seed in 1u64..u64::MAX,
        offset_s in 0.0f64..1.0e4,
        drift_ppm in -100.0f64..100.0,
        jitter_ms in 0.05f64..2.0,
        steps in proptest::collection::vec(
            (5usize..115, prop_oneof![-1.0e7f64..1.0e7, -5.0e3f64..5.0e3], any::<bool>()),
            0..3,
        ),
        period_ms in 50.0f64..500.0,
    ) {
        let mut rng = Jitter(seed);
        let mut offset_us = offset_s * 1e6;
        let mut sync: ClockSync<32> = ClockSync::new();
        let mut checked = 0;
        // a step not yet followed by an exchange that is not an outlier
        let mut blind = false;
        for k in 0..120usize {
            let t1 = 1.0e6 + k as f64 * period_ms * 1e3;
            for &(at, jump, reset) in &steps {
                if at == k {
                    blind = true;
                    // a reset starts the board's clock again near 1 s; a
                    // jump never takes it below that
                    let floor = 1.0e6 - t1 * (1.0 + drift_ppm * 1e-6);
                    offset_us = if reset { floor } else { (offset_us + jump).max(floor) };
                }
            }
            let board = |host_us: f64| host_us * (1.0 + drift_ppm * 1e-6) + offset_us;
            let spike = if rng.next_unit() < 0.05 { 50_000.0 } else { 0.0 };
            let out = 2_000.0 + rng.exp(jitter_ms * 1e3) + spike;
            let hold = 100.0 + 200.0 * rng.next_unit();
            let back = 500.0 + rng.exp(jitter_ms * 1e3);
            let t2 = board(t1 + out);
            let t3 = board(t1 + out + hold);
            let t4 = t1 + out + hold + back;
            let e = Exchange {
                host_send_us: t1.round() as i64,
                device_receive_us: t2.round() as i64,
                device_send_us: t3.round() as i64,
                host_receive_us: t4.round() as i64,
            };
            let outliers = sync.outliers();
            sync.push(e).expect("possible timestamps");
            blind &= sync.outliers() > outliers;
            let est = sync.estimate().expect("exchanges");
            if blind {
                continue;
            }
            // from this exchange until the next, at whole and odd times
            for q in 0..5 {
                let host = t4 + f64::from(q) * period_ms * 1e3 / 5.0;
                let truth = board(host) - host;
                let err = (est.offset_at_us(host) - truth).abs();
                let rounding = 1.0; // whole microseconds
                prop_assert!(err <= est.bound_at_us(host) + rounding,
                    "exchange {}: error {} us, bound {} us", k, err, est.bound_at_us(host));
                let mapped = sync.device_to_host_us(board(host).round()).expect("estimate");
                prop_assert!((mapped - host).abs() <= est.bound_at_us(host) + 2.0 * rounding);
                checked += 1;
            }
        }
        prop_assert!(checked >= 500, "{} checks", checked);
        prop_assert_eq!(sync.steps() as usize <= steps.len(), true);
    }
}
