//! Raw boards (wire kind 5) through the sans-IO receiver: their samples
//! fused on the host by one VQF per board, under the network's faults.
//! The truth: board `i` turns at 10 rad/s in place (see `net`), its IMU
//! reading the truth's rate, gravity and (9-axis) the field, as the BNO055's
//! registers; VQF's 9D world is the truth's (east-north-up).

#![allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]

use std::cell::Cell;
use std::rc::Rc;

use mimu_calib::Vec3;
use mimu_calib::live::receiver::{BoardState, MAX_FILL_S, ReceiverOptions};

use crate::net::{GRAVITY, Net, OMEGA, truth, truth_rate};

/// A network of `n` raw boards.
fn raw_net(n: usize, nine_d: bool) -> Net {
    let mut net = Net::new(n, ReceiverOptions::default());
    net.raw = Some(nine_d);
    net
}

/// The largest error of board `i`'s values against its truth, rad, in the
/// frames after `from_us`, less what each value's clock bound allows: the
/// fusion's own error.
fn fusion_error(net: &Net, i: usize, from_us: f64) -> f64 {
    net.frames
        .iter()
        .filter(|f| f.t_us >= from_us && f.present[i])
        .map(|f| {
            let err = f64::from(f.glob_from_sensor[i].angle_between(truth(i, f.t_us)));
            (err - OMEGA * f.time_bound_us[i] * 1e-6).max(0.0)
        })
        .fold(0.0, f64::max)
}

/// The tilt's largest error (the angle between the true and the fused up
/// in the sensor's frame), deg, after `from_us`: what 6D gets right.
fn tilt_error_deg(net: &Net, i: usize, from_us: f64) -> f32 {
    net.frames
        .iter()
        .filter(|f| f.t_us >= from_us && f.present[i])
        .map(|f| {
            let up_fused = f.glob_from_sensor[i].inverse() * Vec3::Z;
            let up_true = truth(i, f.t_us).inverse() * Vec3::Z;
            up_fused.angle_between(up_true).to_degrees()
        })
        .fold(0.0, f32::max)
}

#[test]
fn raw_9_axis_boards_give_their_true_orientations_with_accelerations_and_rates() {
    let mut net = raw_net(3, true);
    net.run(6_000_000);
    net.check_healthy(&[0, 1, 2]);
    for i in 0..3 {
        let c = net.rx.status(i, net.now).expect("board").counters;
        assert_eq!(
            (c.lost, c.filled, c.unfused, c.fusion_restarts, c.invalid),
            (0, 0, 0, 0, 0),
            "{c:?}"
        );
        assert_eq!(net.rx.heading_shared(i), Some(true));
        // VQF's 9D heading has settled after 3 s
        let err = fusion_error(&net, i, 3e6).to_degrees();
        println!("board {i}: 9D within {err:.3} deg of the truth after 3 s");
        assert!(err < 1.0, "board {i}: {err:.3} deg");
    }
    // each value comes with its board's specific force and rate, at its time
    let f = net.frames.last().expect("frames");
    for i in 0..3 {
        let acc = f.acc_sensor[i].expect("a raw board's acceleration");
        let gyr = f.gyr_sensor[i].expect("a raw board's rate");
        let q = truth(i, f.t_us);
        assert!((q * acc - GRAVITY).length() < 0.3, "board {i}: {acc}");
        // the BNO055's 1/16 deg/s, and the value's time within its bound
        let rate = truth_rate(i, f.t_us);
        assert!(
            (gyr - rate).length() < 0.01 * OMEGA as f32,
            "board {i}: {gyr} vs {rate}"
        );
    }
}

#[test]
fn raw_6_axis_boards_get_the_true_tilt_and_say_their_heading_is_their_own() {
    let mut net = raw_net(2, false);
    net.run(4_000_000);
    net.check_healthy(&[0, 1]);
    for i in 0..2 {
        assert_eq!(net.rx.heading_shared(i), Some(false));
        let tilt = tilt_error_deg(&net, i, 1e6);
        println!("board {i}: 6D tilt within {tilt:.3} deg after 1 s");
        assert!(tilt < 1.0, "board {i}: {tilt:.3} deg");
    }
}

#[test]
fn lost_raw_samples_are_filled_counted_and_the_orientation_holds() {
    let mut net = raw_net(2, true);
    let dropped = Rc::new(Cell::new(0u64));
    let count = Rc::clone(&dropped);
    let mut k = 0u64;
    net.fault = Box::new(move |now, i, b| {
        if i == 0 && now < 5_500_000 {
            k += 1;
            // every 10th sample of board 0, and a run of 3 every 100
            if k > 1 && (k.is_multiple_of(10) || k % 100 < 3) {
                count.set(count.get() + 1);
                return vec![];
            }
        }
        vec![(b, 0)]
    });
    net.run(6_000_000);
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    // every sample dropped is filled; the sequence window has counted as
    // lost all but those among the last 128 numbers
    assert_eq!(c.filled, dropped.get(), "{c:?}");
    assert!(c.lost <= c.filled && c.lost + 16 >= c.filled, "{c:?}");
    assert_eq!((c.unfused, c.fusion_restarts), (0, 0), "{c:?}");
    let err = fusion_error(&net, 0, 3e6).to_degrees();
    println!(
        "board 0, {} of {} samples lost: within {err:.3} deg",
        c.lost,
        c.received + c.lost
    );
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn reordered_raw_samples_are_put_back_in_order_within_the_hold_and_dropped_after() {
    let mut net = raw_net(2, true);
    let late = Rc::new(Cell::new((0u64, 0u64)));
    let count = Rc::clone(&late);
    let mut k = 0u64;
    net.fault = Box::new(move |now, i, b| {
        if i == 0 && now > 500_000 && now < 5_500_000 {
            k += 1;
            // every 7th 15 ms late (within the 30 ms hold), every 50th
            // 80 ms late (after it)
            let (within, after) = count.get();
            if k.is_multiple_of(50) {
                count.set((within, after + 1));
                return vec![(b, 80_000)];
            }
            if k.is_multiple_of(7) {
                count.set((within + 1, after));
                return vec![(b, 15_000)];
            }
        }
        vec![(b, 0)]
    });
    net.run(6_000_000);
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    let (within, after) = late.get();
    // every one after the hold: its place filled, itself dropped; those
    // within it are used
    assert_eq!(c.unfused, after, "{c:?}");
    assert_eq!(c.filled, after, "{c:?}");
    // (one 15 ms late arrives in order when the sample after it is one of
    // the 80 ms late)
    assert!(
        c.reordered + after >= within && c.reordered <= within,
        "{c:?} {within}"
    );
    assert_eq!((c.lost, c.fusion_restarts), (0, 0), "{c:?}");
    let err = fusion_error(&net, 0, 3e6).to_degrees();
    println!("board 0, {within} reordered and {after} too late: within {err:.3} deg");
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn a_gap_longer_than_the_fill_restarts_the_filter_and_it_comes_back() {
    let mut net = raw_net(2, true);
    net.fault = Box::new(move |now, i, b| {
        // board 0 silent from 2 s to 2.8 s
        if i == 0 && (2_000_000..2_800_000).contains(&now) {
            return vec![];
        }
        vec![(b, 0)]
    });
    const { assert!(0.8 > MAX_FILL_S) };
    net.run(7_000_000);
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!(c.fusion_restarts, 1, "{c:?}");
    assert_eq!(c.filled, 0, "{c:?}");
    let err = fusion_error(&net, 0, 6e6).to_degrees();
    println!("board 0 after its restart: within {err:.3} deg");
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn a_rebooted_raw_board_gets_a_new_filter_and_comes_back() {
    let mut net = raw_net(2, true);
    net.run(3_000_000);
    net.sims[0].board.reboot(0x7777, 5e9);
    net.run(8_000_000);
    net.check_healthy(&[0, 1]);
    let st = net.rx.status(0, net.now).expect("board");
    assert_eq!(st.counters.reboots, 1, "{st:?}");
    assert_eq!(st.state, BoardState::Live);
    let err = fusion_error(&net, 0, 7e6).to_degrees();
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn bit_flipped_raw_samples_are_corrupted_and_counted_lost() {
    let mut net = raw_net(2, true);
    let flipped = Rc::new(Cell::new(0u64));
    let count = Rc::clone(&flipped);
    let mut k = 0u64;
    net.fault = Box::new(move |now, i, mut b| {
        if i == 0 && now < 3_000_000 {
            k += 1;
            if k.is_multiple_of(11) {
                let bit = (k * 29) as usize % (b.len() * 8);
                b[bit / 8] ^= 1 << (bit % 8);
                count.set(count.get() + 1);
            }
        }
        vec![(b, 0)]
    });
    net.run(5_000_000);
    net.check_healthy(&[0, 1]);
    let c = net.rx.counters();
    assert_eq!(c.corrupted + c.foreign, flipped.get(), "{c:?}");
    let b = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!(b.lost, flipped.get(), "{b:?}");
    assert!(b.filled >= b.lost, "{b:?}");
    let err = fusion_error(&net, 0, 4e6).to_degrees();
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn non_finite_raw_values_and_mixed_kinds_are_refused_and_counted_exactly() {
    use mimu_calib::live::receiver::{Handled, Refusal};
    use mimu_calib::live::wire::{Body, MAX_PACKET, Packet, Payload, RawPayload};
    let mut net = raw_net(1, true);
    net.run(2_000_000);
    let before = net.rx.status(0, net.now).expect("board").counters;
    let (boot, from) = (net.sims[0].board.boot, net.sims[0].addr);
    let device = net.sims[0].board.device_us(net.now as f64);
    let mut buf = [0u8; MAX_PACKET];
    let mut send = |net: &mut Net, seq: u32, body: Body| {
        let p = Packet {
            board: 0,
            boot,
            seq,
            body,
        };
        let n = p.encode(&mut buf, None).expect("fits");
        net.rx.handle(&buf[..n], from, net.now)
    };
    let seq = net.sims[0].board.seq;
    let mut nan = [0.0f32; 9];
    nan[7] = f32::NAN; // the gyroscope's y
    let raw_nan = Body::RawSample {
        device_time_us: device,
        payload: RawPayload::F32(nan),
    };
    assert_eq!(
        send(&mut net, seq + 1000, raw_nan),
        Handled::Refused(Refusal::Invalid)
    );
    let quat = Body::Sample {
        device_time_us: device,
        payload: Payload::F32([1.0, 0.0, 0.0, 0.0]),
    };
    assert_eq!(
        send(&mut net, seq + 1001, quat),
        Handled::Refused(Refusal::MixedKinds)
    );
    let after = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!(after.invalid - before.invalid, 1);
    assert_eq!(after.mixed_kinds - before.mixed_kinds, 1);
    assert_eq!(after.received - before.received, 2);
    // and the board goes on
    net.run(3_000_000);
    net.check_healthy(&[0]);
    let err = fusion_error(&net, 0, 2.5e6).to_degrees();
    assert!(err < 1.0, "{err:.3} deg");
}

#[test]
fn a_board_claiming_a_high_rate_cannot_make_one_gap_cost_more_than_max_fill_steps() {
    use mimu_calib::live::receiver::{MAX_FILL, Receiver};
    use mimu_calib::live::sim::SimBoard;
    use mimu_calib::live::wire::{MAX_PACKET, RawReading};
    let mut rx = Receiver::new(&[0], ReceiverOptions::default()).expect("valid");
    let mut board = SimBoard::new(0, 9, 0.0, 0.0);
    let from = crate::net::addr(40_000);
    let still = RawReading {
        acc_m_s2: GRAVITY,
        gyr_rad_s: Vec3::ZERO,
        mag_ut: None,
    };
    let mut buf = [0u8; MAX_PACKET];
    // 200 kHz by its sample times: a gap of 10 000 numbers is 50 ms
    let mut send = |board: &mut SimBoard, k: u64, arrival_us: u64| {
        let n = board.raw_sample(k as f64 * 5.0, &still, &mut buf);
        rx.handle(&buf[..n], from, arrival_us);
    };
    for k in 0..20 {
        send(&mut board, k, 1_000 + k);
    }
    board.seq += 10_000;
    send(&mut board, 10_020, 100_000);
    // its hold over, the gap is given up on
    let mut frame = rx.new_frame();
    while rx.next_frame(200_000, &mut frame) {}
    let c = rx.status(0, 200_000).expect("board").counters;
    const { assert!(10_000 > MAX_FILL) };
    assert_eq!((c.filled, c.fusion_restarts), (0, 1), "{c:?}");
}

/// One x-IMU3 device of x-io's lower-body log (`tests/data/ximu3`): its
/// raw samples (`Inertial.csv`, each magnetometer sample of
/// `Magnetometer.csv` joined to the first inertial sample at or after it)
/// and its own quaternions, (device µs, w x y z).
fn ximu3_device(dir: &std::path::Path) -> (Timed<RawReading9>, Timed<Quat>) {
    let rows = |file: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(dir.join(file))
            .expect("the log")
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|x| x.trim().parse().expect("a number"))
                    .collect()
            })
            .collect()
    };
    let mag = rows("Magnetometer.csv");
    let mut next_mag = 0;
    let inertial = rows("Inertial.csv")
        .into_iter()
        .map(|r| {
            let mut m = None;
            while next_mag < mag.len() && mag[next_mag][0] <= r[0] {
                let v = &mag[next_mag];
                // x-io's arbitrary units (about 1) to about uT, so that the
                // BNO055's 1/16 uT steps do not matter (VQF takes any unit)
                m = Some(Vec3::new(v[1] as f32, v[2] as f32, v[3] as f32) * 50.0);
                next_mag += 1;
            }
            let v = |k: usize| Vec3::new(r[k] as f32, r[k + 1] as f32, r[k + 2] as f32);
            let reading = RawReading9 {
                gyr_rad_s: v(1) * std::f32::consts::PI / 180.0,
                acc_m_s2: v(4) * 9.80665,
                mag_ut: m,
            };
            (r[0], reading)
        })
        .collect();
    let quats = rows("Quaternion.csv")
        .into_iter()
        .map(|r| {
            (
                r[0],
                Quat::from_xyzw(r[2] as f32, r[3] as f32, r[4] as f32, r[1] as f32),
            )
        })
        .collect();
    (inertial, quats)
}

use mimu_calib::Quat;
use mimu_calib::live::wire::RawReading as RawReading9;

/// Values at times, µs.
type Timed<T> = Vec<(f64, T)>;

/// The median interval of `samples`' times.
fn median_interval<T>(samples: &[(f64, T)]) -> f64 {
    let mut d: Vec<f64> = samples.windows(2).map(|w| w[1].0 - w[0].0).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// Real raw samples, not the simulator's: x-io's seven x-IMU3s (18.6 s of
/// walking) streamed as raw boards, the BNO055's registers at 50 Hz on
/// their own device times, fused on the host. Against x-io's own fusion
/// of the same samples, each board's orientation differs by one turn about
/// the vertical (x-io's north-west-up against VQF's east-north-up), tilted
/// by what the two filters disagree on: 0.95-2.42 deg RMS, as offline VQF
/// of the same log (`examples/compare_orientation.rs`: 1.00-2.33).
#[test]
fn the_ximu3_logs_raw_samples_fused_on_the_host_agree_with_x_ios_own_orientations() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ximu3/whole_log");
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .expect("the log")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    let devices: Vec<_> = dirs.iter().map(|d| ximu3_device(d)).collect();
    let t0 = devices
        .iter()
        .map(|(raw, _)| raw[0].0)
        .fold(f64::INFINITY, f64::min);
    // host time: the log's, from 0.5 s (the boards' clocks synchronised
    // by then; the filters run from their first sample)
    let host = |t: f64| t - t0 + 500_000.0;
    let mut net = Net::new(devices.len(), ReceiverOptions::default());
    for (i, (raw, _)) in devices.iter().enumerate() {
        net.sims[i].next_us = f64::INFINITY; // no samples of its own
        // numbered as a board counts its samples: the log's 40 ms gaps
        // (packets x-io's host lost) are numbers missing
        let (first, period) = (raw[0].0, median_interval(raw));
        net.replay.push(
            raw.iter()
                .map(|(t, r)| (host(*t), ((t - first) / period).round() as u32, *r))
                .collect(),
        );
    }
    let end = devices
        .iter()
        .map(|(raw, _)| host(raw.last().expect("samples").0))
        .fold(0.0, f64::max);
    net.run(end as u64 + 200_000);
    for (i, (dir, (_, quats))) in dirs.iter().zip(&devices).enumerate() {
        let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("?");
        let c = net.rx.status(i, net.now).expect("board").counters;
        assert_eq!(
            (c.invalid, c.unfused, c.fusion_restarts),
            (0, 0, 0),
            "{name}: {c:?}"
        );
        // the log's own gaps, filled
        assert!(c.filled > 0, "{name}: {c:?}");
        assert_eq!(net.rx.heading_shared(i), Some(true), "{name}");
        // x-io's own orientation at each frame's time, slerped
        let tilts: Vec<f64> = net
            .frames
            .iter()
            .filter(|f| f.present[i] && f.t_us >= host(t0) + 2e6)
            .filter_map(|f| {
                let k = quats.partition_point(|(t, _)| host(*t) < f.t_us);
                let ((ta, a), (tb, b)) = (quats.get(k.checked_sub(1)?)?, quats.get(k)?);
                let along = ((f.t_us - host(*ta)) / (tb - ta)) as f32;
                let own = a.slerp(*b, along);
                let turn = f.glob_from_sensor[i] * own.inverse();
                Some(f64::from(
                    (turn * Vec3::Z).angle_between(Vec3::Z).to_degrees(),
                ))
            })
            .collect();
        assert!(tilts.len() > 500, "{name}: {} frames", tilts.len());
        let rms = (tilts.iter().map(|x| x * x).sum::<f64>() / tilts.len() as f64).sqrt();
        println!(
            "{name}: tilt from x-io's own {rms:.2} deg RMS over {} frames",
            tilts.len()
        );
        assert!(rms < 3.0, "{name}: {rms:.2} deg RMS");
    }
}
