//! The sans-IO receiver under every fault the probes found, reproducibly:
//! simulated boards and a simulated network (delay, jitter, loss,
//! duplication, reordering, corruption, spoofing), with the receiver fed
//! bytes, addresses and times. Every test checks the same four things:
//!
//! - the healthy boards keep producing frames;
//! - no frame carries another source's data;
//! - no frame's time error exceeds the clock bound it reports;
//! - the counters equal what was injected.
//!
//! The truth: board `i` turns at 10 rad/s about its own axis, so a clock
//! error of 1 ms is 0.01 rad in the frame, and a spoofer's orientation is
//! half a turn off.

#![allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss
)]

use std::cell::Cell;
use std::rc::Rc;

use mimu_calib::Quat;
use mimu_calib::live::receiver::{BoardState, ReceiverOptions};
use mimu_calib::live::sim::SimBoard;
use mimu_calib::live::wire::{Body, Key, MAX_PACKET, Packet, Payload};

use crate::net::{Net, addr, truth};

#[test]
fn clean_network_every_board_live_every_frame_complete_nothing_counted() {
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    for i in 0..3 {
        let c = net.rx.status(i, net.now).expect("board").counters;
        assert_eq!(
            (
                c.lost,
                c.duplicates,
                c.too_old,
                c.bad_time,
                c.reboots,
                c.clock_steps
            ),
            (0, 0, 0, 0, 0, 0)
        );
        // until two exchanges (50 ms apart) establish the clock
        assert!(c.before_sync <= 6, "{c:?}");
        let st = net.rx.status(i, net.now).expect("board");
        assert!(st.clock_bound_us < 500.0, "{st:?}");
        assert!((st.rate_hz - 100.0).abs() < 2.0, "{st:?}");
    }
    let complete = net.frames.iter().filter(|f| f.is_complete()).count();
    assert!(complete >= 280, "{complete} complete frames in 3 s");
    assert_eq!(net.sent_elsewhere, 0);
}

#[test]
fn bit_flips_are_counted_as_corrupted_and_lost_never_used() {
    let mut net = Net::new(3, ReceiverOptions::default());
    let flipped = Rc::new(Cell::new(0u64));
    let count = Rc::clone(&flipped);
    let mut k = 0u64;
    net.fault = Box::new(move |now, i, mut b| {
        if i == 0 {
            k += 1;
            // one bit of every 7th packet, anywhere in it, until 2 s before the end
            if k.is_multiple_of(7) && now < 2_000_000 {
                let bit = (k * 31) as usize % (b.len() * 8);
                b[bit / 8] ^= 1 << (bit % 8);
                count.set(count.get() + 1);
            }
        }
        vec![(b, 0)]
    });
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    let c = net.rx.counters();
    // a flipped magic or version byte is "foreign", every other flip fails the CRC
    assert_eq!(c.corrupted + c.foreign, flipped.get(), "{c:?}");
    assert!(flipped.get() > 20);
    // and each is a sample never received
    assert_eq!(
        net.rx.status(0, net.now).expect("board").counters.lost,
        flipped.get()
    );
}

#[test]
fn truncated_and_padded_packets_are_malformed_and_counted() {
    let mut net = Net::new(2, ReceiverOptions::default());
    let damaged = Rc::new(Cell::new(0u64));
    let count = Rc::clone(&damaged);
    let mut k = 0u64;
    net.fault = Box::new(move |_, i, mut b| {
        if i == 1 {
            k += 1;
            if k.is_multiple_of(10) {
                if k.is_multiple_of(20) {
                    b.truncate(b.len() - 3);
                } else {
                    b.push(0);
                }
                count.set(count.get() + 1);
            }
        }
        vec![(b, 0)]
    });
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.counters();
    // a cut or padded packet fails its CRC first
    assert_eq!(c.corrupted + c.malformed, damaged.get(), "{c:?}");
    assert_eq!(damaged.get(), 30);
}

#[test]
fn duplicates_are_dropped_and_counted_exactly_and_are_not_loss() {
    let mut net = Net::new(2, ReceiverOptions::default());
    let doubled = Rc::new(Cell::new(0u64));
    let count = Rc::clone(&doubled);
    let mut k = 0u64;
    net.fault = Box::new(move |_, i, b| {
        if i == 0 {
            k += 1;
            if k.is_multiple_of(5) {
                count.set(count.get() + 1);
                return vec![(b.clone(), 0), (b, 2_000)];
            }
        }
        vec![(b, 0)]
    });
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!((c.duplicates, c.lost), (doubled.get(), 0), "{c:?}");
    assert_eq!(doubled.get(), 60);
}

#[test]
fn reordering_within_the_window_is_neither_loss_nor_a_drop() {
    // the probe's 0,1,3,2,4 reported "lost 2"
    let mut net = Net::new(2, ReceiverOptions::default());
    let mut k = 0u64;
    net.fault = Box::new(move |_, i, b| {
        let mut extra = 0;
        if i == 0 {
            k += 1;
            // every third packet of board 0 overtaken by the next two (25 ms late)
            if k.is_multiple_of(3) {
                extra = 25_000;
            }
        }
        vec![(b, extra)]
    });
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!((c.lost, c.duplicates), (0, 0), "{c:?}");
    // at most the one sample overtaken across the moment the clock was
    // established: older than the first one kept
    assert!(c.too_old <= 1, "{c:?}");
    assert!(c.reordered >= 95, "{c:?}");
}

#[test]
fn a_delayed_and_jittered_board_keeps_honest_frames() {
    // board 1's samples 30 ms late, plus up to 20 ms of jitter (reordering
    // them among themselves): within the 60 ms latency, every frame has it
    let mut net = Net::new(3, ReceiverOptions::default());
    let mut k = 0u64;
    net.fault = Box::new(move |_, i, b| {
        if i == 1 {
            k += 1;
            return vec![(b, 30_000 + (k * 7919) % 20_000)];
        }
        vec![(b, 0)]
    });
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    let c = net.rx.status(1, net.now).expect("board").counters;
    assert_eq!(
        (c.lost, c.duplicates, c.too_old, c.late),
        (0, 0, 0, 0),
        "{c:?}"
    );
    assert!(c.reordered > 100, "{c:?}");
}

#[test]
fn losses_are_counted_exactly() {
    let mut net = Net::new(3, ReceiverOptions::default());
    let dropped = Rc::new(Cell::new(0u64));
    let counter = Rc::clone(&dropped);
    let mut k = [0u64; 3];
    net.fault = Box::new(move |now, i, b| {
        k[i] += 1;
        // every 37th sample of board 2 lost, until 0.5 s before the end
        if i == 2 && k[i] % 37 == 0 && now < 2_500_000 {
            counter.set(counter.get() + 1);
            return vec![];
        }
        vec![(b, 0)]
    });
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    let c = net.rx.status(2, net.now).expect("board").counters;
    assert_eq!(c.lost, dropped.get());
    assert!(c.lost > 5);
}

#[test]
fn a_150_ms_stall_loses_nothing_and_ages_are_never_negative() {
    // the probe's stall reported "lost 210" with nothing lost
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(2_000_000);
    net.stall_until = 2_150_000;
    net.run(2_150_000);
    for i in 0..3 {
        let st = net.rx.status(i, net.now).expect("board");
        assert!(st.age_s >= 0.0 && st.age_s < 0.2, "{st:?}");
    }
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    for i in 0..3 {
        let st = net.rx.status(i, net.now).expect("board");
        assert_eq!(st.counters.lost, 0, "{st:?}");
        // the frames of the stall are made afterwards, from the data kept
        assert!(net.present(i, 2_000_000.0, 2_150_000.0) >= 14, "board {i}");
        // a status asked for an earlier time than the newest sample: 0, not negative
        assert!(net.rx.status(i, 0).expect("board").age_s.abs() < f64::EPSILON);
    }
}

#[test]
fn a_reboot_on_the_same_port_is_recognised_and_its_clock_established_again() {
    for clock_after in [1_000.0, 5e12, -2.0e6] {
        // near the host's clock (the probe's 3.14 s of silent error), far
        // ahead, and behind the old one
        let mut net = Net::new(3, ReceiverOptions::default());
        net.run(2_000_000);
        let offset = clock_after - 2_000_000.0;
        net.sims[0]
            .board
            .reboot(0xbeef, if clock_after < 0.0 { 3.0e6 } else { offset });
        net.run(4_000_000);
        net.check_frames();
        net.check_healthy(&[0, 1, 2]);
        let c = net.rx.status(0, net.now).expect("board").counters;
        assert_eq!((c.reboots, c.lost), (1, 0), "{c:?}");
        assert!(net.present(0, 2_600_000.0, 4_000_000.0) >= 130);
        assert_eq!(net.rx.status(0, net.now).expect("board").boot, Some(0xbeef));
    }
}

#[test]
fn a_reboot_onto_a_new_port_rebinds_after_the_old_port_falls_silent() {
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(2_000_000);
    // the board is off for 1 s, then back with a new boot id on a new port
    net.sims[0].on = false;
    net.run(3_000_000);
    assert_eq!(
        net.rx.status(0, net.now).expect("board").state,
        BoardState::Stale
    );
    net.sims[0].board.reboot(0xb007, 12_345.0);
    net.sims[0].addr = addr(41_234);
    net.sims[0].next_us = net.now as f64;
    net.sims[0].on = true;
    net.run(5_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    let st = net.rx.status(0, net.now).expect("board");
    assert_eq!((st.source, st.counters.reboots), (Some(addr(41_234)), 1));
    // back in frames within 0.3 s (the probe: 0 frames for 11 s)
    assert!(net.present(0, 3_300_000.0, 4_300_000.0) >= 95);
}

#[test]
fn a_spoofed_source_is_refused_shown_and_never_in_a_frame() {
    for new_boot in [false, true] {
        let mut net = Net::new(2, ReceiverOptions::default());
        net.run(1_000_000);
        // a second source sends as board 0, half a turn off the truth
        let mut spoofer = SimBoard::new(0, if new_boot { 0x666 } else { 0x1000 }, 1e9, 0.0);
        let mut buf = [0u8; MAX_PACKET];
        let mut sent = 0;
        for k in 0..200 {
            net.run(1_000_000 + k * 10_000);
            let t = net.now as f64;
            let n = spoofer.sample(
                t,
                truth(0, t) * Quat::from_rotation_y(std::f32::consts::PI),
                &mut buf,
            );
            net.send_to_host(buf[..n].to_vec(), addr(6666), 0);
            sent += 1;
        }
        net.run(3_200_000);
        let st = net.rx.status(0, net.now).expect("board");
        assert_eq!(st.counters.source_refused, sent, "{st:?}");
        assert_eq!(st.state, BoardState::SourceRefused);
        assert_eq!(st.source, Some(addr(40_000)));
        net.check_frames();
        assert!(net.present(0, 2_000_000.0, 3_000_000.0) >= 95);
        assert_eq!(net.sent_elsewhere, 0, "nothing is sent to the spoofer");
    }
}

#[test]
fn forged_sync_responses_from_another_socket_are_refused() {
    let mut net = Net::new(2, ReceiverOptions::default());
    net.run(1_000_000);
    let mut buf = [0u8; MAX_PACKET];
    for k in 0..100u32 {
        net.run(1_000_000 + u64::from(k) * 20_000);
        let p = Packet {
            board: 1,
            boot: 0x1001,
            seq: k,
            body: Body::SyncResponse {
                host_send_us: net.now,
                device_receive_us: 1,
                device_send_us: 2,
            },
        };
        let n = p.encode(&mut buf, None).expect("fits");
        net.send_to_host(buf[..n].to_vec(), addr(7777), 0);
        // and from the board's own address, guessing request ids
        net.send_to_host(buf[..n].to_vec(), addr(40_001), 0);
    }
    net.run(5_500_000); // the refusals are shown for 2 s
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(1, net.now).expect("board").counters;
    assert_eq!(
        (c.source_refused, c.bad_responses, c.clock_steps),
        (100, 100, 0),
        "{c:?}"
    );
}

#[test]
fn a_sweep_of_unknown_ids_gets_no_reply_and_no_table_entry() {
    // the probe: one sample per id 10..65535 made the host send 1.0 M requests
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(1_000_000);
    let mut buf = [0u8; MAX_PACKET];
    for id in 3..=u16::MAX {
        let mut b = SimBoard::new(id, 1, 0.0, 0.0);
        let n = b.sample(net.now as f64, Quat::IDENTITY, &mut buf);
        net.rx.handle(&buf[..n], addr(9000 + id % 100), net.now);
    }
    let before = (0..3)
        .map(|i| {
            net.rx
                .status(i, net.now)
                .expect("board")
                .counters
                .requests_sent
        })
        .sum::<u64>();
    net.run(3_000_000);
    assert_eq!(net.rx.counters().unknown_board, u64::from(u16::MAX) - 2);
    assert_eq!(net.sent_elsewhere, 0);
    let after = (0..3)
        .map(|i| {
            net.rx
                .status(i, net.now)
                .expect("board")
                .counters
                .requests_sent
        })
        .sum::<u64>();
    // 3 boards, one request every 0.2 s each
    assert!(
        after - before <= 3 * 11,
        "{} requests in 2 s",
        after - before
    );
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
}

#[test]
fn a_clock_step_without_a_reboot_is_detected_and_never_gives_wrong_frames() {
    let mut net = Net::new(2, ReceiverOptions::default());
    net.run(2_000_000);
    net.sims[1].board.offset_us += 2.0e6; // the board's clock jumps 2 s ahead
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(1, net.now).expect("board").counters;
    assert_eq!(c.clock_steps, 1, "{c:?}");
    assert!(c.bad_time > 0, "{c:?}"); // samples from "the future" until the step was seen
}

#[test]
fn overflowing_and_absurd_timestamps_are_refused_and_stop_nothing() {
    // the probe: one sample with bit 55 of its time flipped stopped every frame
    let mut net = Net::new(2, ReceiverOptions::default());
    net.run(1_000_000);
    let mut buf = [0u8; MAX_PACKET];
    let sample = |t: u64| Packet {
        board: 0,
        boot: 0x1000,
        seq: 50_000,
        body: Body::Sample {
            device_time_us: t,
            payload: Payload::F32([1.0, 0.0, 0.0, 0.0]),
        },
    };
    for (k, t) in [1u64 << 55 | 1_000_000_000, u64::MAX, 0]
        .into_iter()
        .enumerate()
    {
        let mut p = sample(t);
        p.seq += k as u32;
        let n = p.encode(&mut buf, None).expect("fits");
        net.send_to_host(buf[..n].to_vec(), addr(40_000), 0);
    }
    for (t2, t3) in [
        (i64::MIN as u64, i64::MAX as u64),
        (u64::MAX, u64::MAX),
        (1 << 63, 1 << 63),
    ] {
        let p = Packet {
            board: 0,
            boot: 0x1000,
            seq: 1,
            body: Body::SyncResponse {
                host_send_us: 1 << 63,
                device_receive_us: t2,
                device_send_us: t3,
            },
        };
        let n = p.encode(&mut buf, None).expect("fits");
        net.send_to_host(buf[..n].to_vec(), addr(40_000), 0);
    }
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let c = net.rx.status(0, net.now).expect("board").counters;
    assert_eq!((c.bad_time, c.bad_responses), (3, 3), "{c:?}");
}

#[test]
fn a_5_khz_board_works_beside_100_hz_boards() {
    // the probe: 0 frames, the 256-sample buffer held less than the latency
    let mut net = Net::new(3, ReceiverOptions::default());
    net.sims[2].period_us = 200.0;
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1, 2]);
    let st = net.rx.status(2, net.now).expect("board");
    assert!((st.rate_hz - 5000.0).abs() < 50.0, "{st:?}");
    assert_eq!(st.counters.overflowed, 0);
}

#[test]
fn a_board_faster_than_its_buffer_is_shown_too_fast_and_stalls_no_one() {
    let options = ReceiverOptions {
        resample: mimu_calib::resample::ResampleOptions {
            capacity: 64,
            ..Default::default()
        },
        ..ReceiverOptions::default()
    };
    let mut net = Net::new(3, options);
    net.sims[2].period_us = 200.0;
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    let st = net.rx.status(2, net.now).expect("board");
    assert_eq!(st.state, BoardState::TooFast, "{st:?}");
    assert!(st.counters.overflowed > 0);
}

#[test]
fn a_silent_board_leaves_the_others_frames_and_is_shown_stale() {
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(1_000_000);
    net.sims[1].on = false;
    net.run(3_000_000);
    net.check_frames();
    net.check_healthy(&[0, 2]);
    let st = net.rx.status(1, net.now).expect("board");
    assert_eq!(st.state, BoardState::Stale);
    assert!(st.age_s > 1.9);
    // a board never heard of is silent
    let mut quiet = Net::new(2, ReceiverOptions::default());
    quiet.sims[1].on = false;
    quiet.run(1_000_000);
    assert_eq!(
        quiet.rx.status(1, quiet.now).expect("board").state,
        BoardState::Silent
    );
    assert!(
        quiet
            .rx
            .status(1, quiet.now)
            .expect("board")
            .age_s
            .is_infinite()
    );
}

#[test]
fn keyed_boards_are_bound_only_through_a_challenge_and_strangers_get_nothing() {
    let key = Key::new(&[42u8; 32]).expect("32 bytes");
    let mut net = Net::keyed(2, &key);
    net.run(2_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
    // unauthenticated packets, and packets with another key, are refused
    let mut buf = [0u8; MAX_PACKET];
    let mut plain = SimBoard::new(0, 0x1000, 1e9, 40.0);
    plain.seq = 10_000;
    let n = plain.sample(net.now as f64, Quat::IDENTITY, &mut buf);
    net.send_to_host(buf[..n].to_vec(), addr(40_000), 0);
    plain.key = Some(Key::new(&[1u8; 32]).expect("32 bytes"));
    let n = plain.sample(net.now as f64, Quat::IDENTITY, &mut buf);
    net.send_to_host(buf[..n].to_vec(), addr(40_000), 0);
    // a replay of a real packet from elsewhere, with a boot id of the past
    let mut old = net.sims[1].board.clone();
    old.boot = 0x0bad;
    let n = old.sample(net.now as f64, truth(1, 0.0), &mut buf);
    net.sims[1].on = false; // even while the board is silent
    net.run(2_700_000);
    net.send_to_host(buf[..n].to_vec(), addr(8888), 0);
    net.run(3_500_000);
    assert_eq!(net.rx.counters().unauthenticated, 2);
    assert_eq!(
        net.rx.status(1, net.now).expect("board").source,
        Some(addr(40_001))
    );
    // three challenges went to the replayer, who could not answer them;
    // then it was forgotten
    assert_eq!(net.sent_elsewhere, 3);
    net.sims[1].on = true;
    net.sims[1].next_us = net.now as f64;
    net.run(5_000_000);
    assert_eq!(net.sent_elsewhere, 3);
    net.check_frames();
    net.check_healthy(&[0, 1]);
}

/// Issue 16, item 1: a small step of a board's clock right after a sync
/// exchange (1 ms network delay each way) made the next 14 frames 2.3 deg
/// off with a bound of about 1 ms; -47 ms slotted samples before kept ones
/// (21.5 deg off), +53 ms likewise. Now the board's own sample times show
/// the step: it leaves the frames (or its bound widens) at once, an
/// exchange is asked for, and no value's bound is below its true error.
#[test]
fn a_small_clock_step_right_after_an_exchange_never_gives_a_value_beyond_its_bound() {
    for jump in [-5_000.0, -47_000.0, 53_000.0, 1_000.0, -1_000.0, 300.0] {
        let mut net = Net::new(2, ReceiverOptions::default());
        net.extra_delay = 700; // about 1 ms each way
        net.run(2_000_000);
        net.step_after_answer = Some((0, jump, 2_000_000));
        net.run(4_000_000);
        assert!(net.step_after_answer.is_none(), "the step was made");
        net.check_frames();
        net.check_healthy(&[0, 1]);
        let c = net.rx.status(0, net.now).expect("board").counters;
        if jump.abs() >= 1_000.0 {
            assert!(c.timing_steps + c.clock_steps >= 1, "{jump}: {c:?}");
        }
        let out = net
            .frames
            .iter()
            .filter(|f| f.t_us >= 1.9e6 && f.t_us < 3.5e6 && !f.present[0])
            .count();
        eprintln!(
            "step {jump} us: {} timing steps, {} clock steps, board out of {out} frames",
            c.timing_steps, c.clock_steps
        );
    }
}

/// Issue 16, item 3: one sync response 5-15 ms late made a board unsynced
/// for 40-50 ms. As in NTP's clock filter, the outlier is kept out of the
/// bound: the board stays in every frame.
#[test]
fn one_slow_sync_response_is_an_outlier_not_an_eviction() {
    for late in [5_000, 10_000, 15_000] {
        let mut net = Net::new(3, ReceiverOptions::default());
        net.run(2_000_000);
        net.late_answer = Some((0, late, 2_000_000));
        net.run(4_000_000);
        assert!(net.late_answer.is_none());
        net.check_frames();
        net.check_healthy(&[0, 1, 2]);
        let missing = net
            .frames
            .iter()
            .filter(|f| f.t_us >= 1.5e6 && f.t_us < 3.8e6 && !f.present[0])
            .count();
        assert_eq!(
            missing, 0,
            "{late} us late: board 0 missing from {missing} frames"
        );
        let c = net.rx.status(0, net.now).expect("board").counters;
        assert_eq!(c.outlier_exchanges, 1, "{c:?}");
    }
}

/// Issue 16, item 2: in keyed mode a stranger replaying one captured,
/// validly tagged hello of an earlier boot, 100 times a second, kept a
/// board powered up late `silent` for as long as it lasted. Now each
/// candidate source has its own challenge: the real board binds within 1 s.
#[test]
fn a_replaying_stranger_never_keeps_a_late_board_from_binding() {
    let key = Key::new(&[42u8; 32]).expect("32 bytes");
    let mut net = Net::keyed(2, &key);
    net.sims[1].on = false;
    let mut old = net.sims[1].board.clone();
    old.boot = 0x0bad;
    let mut buf = [0u8; MAX_PACKET];
    let n = old.hello(0.0, 100, &mut buf);
    let replay = buf[..n].to_vec();
    let mut t = 0;
    let mut bound_at = None;
    while t < 4_000_000 {
        if t == 1_000_000 {
            net.sims[1].on = true;
            net.sims[1].next_us = t as f64;
        }
        net.send_to_host(replay.clone(), addr(8888), 0);
        t += 10_000;
        net.run(t);
        if bound_at.is_none()
            && net.rx.status(1, net.now).expect("board").source == Some(addr(40_001))
        {
            bound_at = Some(t);
        }
    }
    let bound_at = bound_at.expect("the real board binds");
    assert!(
        bound_at <= 2_000_000,
        "bound {} ms after power-up",
        (bound_at - 1_000_000) / 1000
    );
    eprintln!("bound {} ms after power-up", (bound_at - 1_000_000) / 1000);
    net.check_frames();
    net.check_healthy(&[0]);
    // in the frames, while the replay goes on and is shown as refused
    let end = net.now as f64 - 100_000.0;
    assert!(net.present(1, end - 1e6, end) >= 95);
    let st = net.rx.status(1, net.now).expect("board");
    assert_eq!(
        (st.source, st.state),
        (Some(addr(40_001)), BoardState::SourceRefused)
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// true error <= reported bound, for every value of every frame, for a
    /// board whose clock steps by 1 to 60 ms, either way, right after an
    /// exchange (hidden from the exchanges until the next one), over 1 ms
    /// of network delay each way.
    #[test]
    fn true_error_of_every_value_never_exceeds_its_bound_through_hidden_steps(
        ms in 1.0f64..60.0,
        back in proptest::bool::ANY,
        delay in 0u64..1_500,
        at in 1_500_000u64..2_500_000,
    ) {
        let mut net = Net::new(2, ReceiverOptions::default());
        net.extra_delay = delay;
        net.run(at);
        let jump = if back { -ms * 1e3 } else { ms * 1e3 };
        net.step_after_answer = Some((0, jump, at));
        net.run(at + 2_500_000);
        proptest::prop_assert!(net.step_after_answer.is_none());
        net.check_frames();
        net.check_healthy(&[0, 1]);
    }
}

/// A step too small to be flagged (below 200 µs) is not seen as one, but
/// it widens the board's bound, before the next exchange and for the
/// clock window's length after it: no value is beyond its bound.
#[test]
fn a_step_too_small_to_flag_still_never_gives_a_value_beyond_its_bound() {
    for (jump, at) in [
        (150.0, 1_600_000),
        (-150.0, 2_000_000),
        (190.0, 2_300_000),
        (-190.0, 1_700_000),
    ] {
        for delay in [0, 700] {
            let mut net = Net::new(2, ReceiverOptions::default());
            net.extra_delay = delay;
            net.run(at);
            net.step_after_answer = Some((0, jump, at));
            net.run(at + 3_000_000);
            assert!(net.step_after_answer.is_none());
            net.check_frames();
            net.check_healthy(&[0, 1]);
            let c = net.rx.status(0, net.now).expect("board").counters;
            assert_eq!(c.timing_steps, 0, "{jump}: {c:?}");
        }
    }
}

/// Issue 31, item 4 (a held-out fault replay): a board's clock stepping
/// back by 5 or 47 ms right after an exchange is counted as a clock step,
/// as a forward one is (not only as a timing step or bad times); a board
/// of 100 Hz that bursts at 200 kHz for 60 ms is shown `too fast`, its
/// overflow counted, and not taken for a run of clock steps; the others'
/// frames go on.
#[test]
fn a_clock_step_back_is_a_clock_step_and_a_burst_is_too_fast() {
    for jump in [-5_000.0, -47_000.0, 53_000.0] {
        let mut net = Net::new(2, ReceiverOptions::default());
        net.extra_delay = 700;
        net.run(2_000_000);
        net.step_after_answer = Some((0, jump, 2_000_000));
        net.run(4_000_000);
        assert!(net.step_after_answer.is_none(), "the step was made");
        let c = net.rx.status(0, net.now).expect("board").counters;
        assert!(c.clock_steps >= 1, "{jump}: {c:?}");
        assert!(c.clock_steps >= c.timing_steps, "{jump}: {c:?}");
        net.check_frames();
        net.check_healthy(&[0, 1]);
    }
    let mut net = Net::new(3, ReceiverOptions::default());
    net.run(2_000_000);
    let before = net.rx.status(2, net.now).expect("board").counters;
    net.sims[2].period_us = 5.0;
    net.run(2_060_000); // 12 000 samples: past the buffer's 8192
    net.sims[2].period_us = 10_000.0;
    net.run(2_100_000);
    let st = net.rx.status(2, net.now).expect("board");
    assert_eq!(st.state, BoardState::TooFast, "{st:?}");
    assert!(st.counters.overflowed > before.overflowed, "{st:?}");
    assert!(
        st.counters.clock_steps <= before.clock_steps + 1,
        "a burst is not a run of steps: {st:?}"
    );
    net.run(4_000_000);
    net.check_frames();
    net.check_healthy(&[0, 1]);
}
