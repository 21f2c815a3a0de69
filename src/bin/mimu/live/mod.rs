//! `mimu live`: the paper's live system. Boards on UDP (or ten simulated
//! ones), the guided calibration, live joint angles, recording; in the
//! terminal, and with `--web` on a web page with the paper's N-pose,
//! T-pose and Record buttons. The application itself is the library's
//! (`mimu_calib::live::app`); these files bind its sockets, serve its page
//! and print.
//!
//! | file | what |
//! |---|---|
//! | `args` | the command line |
//! | `boards` | which board is on which segment |
//! | `slimevr` | SlimeVR trackers: `--trackers`, `--discover`, simulated trackers |
//! | `run` | the loop: the host, the application, the page, the terminal |
//! | `page` | the page's state as JSON |

mod args;
mod boards;
mod page;
mod run;
mod slimevr;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use mimu_calib::Vec3;
use mimu_calib::live::host::{Host, read_key_file};
use mimu_calib::live::receiver::ReceiverOptions;
use mimu_calib::live::sim::{BoardSim, spawn_simulated_boards_as};

pub use args::{LiveArgs, WireProtocol};
use boards::{board_ids, fail, ten_link_names};
use run::{run_live, serve_web, simulated_person};

use crate::Failure;

pub fn exec(args: &LiveArgs) -> Result<(), Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // Every Ctrl-C only sets the flag: the loop ends, the recording closes.
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).map_err(fail)?;
    let names = ten_link_names()?;
    let slimevr = args.protocol == WireProtocol::Slimevr;
    if let Some(n) = args.simulate
        && n != names.len()
    {
        return Err(Failure::Usage(format!(
            "--simulate takes {}: the ten-link model's boards",
            names.len()
        )));
    }
    if args.simulate.is_some() && args.boards.is_some() {
        return Err(Failure::Usage(
            "--boards is for real boards: the simulator has its own ten".into(),
        ));
    }
    if args.simulate_axes.is_some() && args.simulate.is_none() {
        return Err(Failure::Usage(
            "--simulate-axes is for simulated sensors: --simulate 10".into(),
        ));
    }
    slimevr::check_usage(args, slimevr)?;
    let port = args.port.unwrap_or(if slimevr {
        mimu_calib::live::slimevr::packet::PORT
    } else {
        5555
    });
    let addr = if args.simulate.is_some() {
        "127.0.0.1:0".to_string()
    } else {
        format!("{}:{port}", args.bind)
    };
    // Every usage error before anything is bound or started.
    let address = |text: &str, flag: &str| {
        use std::net::ToSocketAddrs;
        match text.to_socket_addrs().map(|mut a| a.next()) {
            Ok(Some(_)) => Ok(()),
            _ => Err(Failure::Usage(format!(
                "--{flag} takes an address such as 127.0.0.1:8080, not {text:?}"
            ))),
        }
    };
    address(&addr, "bind")?;
    if let Some(web) = &args.web {
        address(web, "web")?;
    }
    if let Some(vmc) = &args.vmc {
        crate::vmc::target(vmc, "--vmc")?;
    }
    if slimevr {
        if let Some(seconds) = args.discover {
            return slimevr::discover(&addr, seconds, &stop);
        }
        return slimevr::exec(args, &addr, names, &stop);
    }
    let key = match &args.key {
        Some(path) => Some(read_key_file(path)?),
        None => None,
    };
    let ids = board_ids(args, &names)?;
    let options = ReceiverOptions {
        key: key.clone(),
        ..ReceiverOptions::default()
    };
    let mut host = Host::bind(&addr, &ids, options)?;
    println!(
        "listening on {} for boards {} (Ctrl-C to stop)",
        host.local_addr()?,
        ids.iter()
            .zip(&names)
            .map(|(id, n)| format!("{id} ({n})"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let web = serve_web(args, &stop)?;
    let mut boards = Vec::new();
    let mut person = None;
    // raw simulated boards: with a magnetometer or without
    let raw = args.simulate_axes.as_deref().map(|a| a == "9");
    if args.simulate.is_some() {
        let p = Arc::new(simulated_person());
        let board = |i: u16| BoardSim {
            raw,
            ..BoardSim::typical(i, key.clone())
        };
        boards = spawn_simulated_boards_as(&host, &p, &board, &stop)?;
        person = Some(p);
        let sent = match raw {
            None => "orientations",
            Some(true) => "raw 9-axis samples, fused here by VQF",
            Some(false) => "raw 6-axis samples, fused here by VQF",
        };
        println!(
            "{} simulated boards started (own clocks, drift, jitter, 1% loss; {sent})",
            names.len()
        );
    }
    // The simulator's world is y-up; the BNO055's and VQF's are z-up.
    let up_glob = if args.simulate.is_some() && raw.is_none() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let result = run_live(args, &mut host, up_glob, web, person, names, &stop);
    for b in boards {
        let _ = b.join();
    }
    result
}
