//! The loop: frames and board states from the host into the library's
//! live application, the page's buttons into it, and what it says and
//! shows out to the terminal and the page.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::Vec3;
use mimu_calib::formats::recording::Recorder;
use mimu_calib::live::app::{LiveApp, LiveEvent, LiveOptions, RecordSink};
use mimu_calib::live::host::{Host, Protocol};
use mimu_calib::live::sim::SimPerson;
use mimu_calib::sim::{Session, SessionConfig};

use super::args::{LiveArgs, WireProtocol};
use crate::Failure;
use crate::web::Web;

/// The person the simulated boards or trackers are worn by: does what
/// the prompts say.
pub fn simulated_person() -> SimPerson {
    SimPerson::reactive(Session::generate(&SessionConfig {
        seed: 6,
        noise_deg: 0.3,
        movement_s: 60.0,
        right_arm_swing_deg: 4.0,
        left_arm_swing_deg: 3.0,
        ..SessionConfig::default()
    }))
}

/// The live page, if asked for.
pub fn serve_web(args: &LiveArgs, stop: &Arc<AtomicBool>) -> Result<Option<Web>, Failure> {
    match &args.web {
        Some(addr) => {
            let web = crate::web::serve(addr, Arc::clone(stop))?;
            println!("web page: http://{}/", web.addr);
            Ok(Some(web))
        }
        None => Ok(None),
    }
}

fn secs<R: Protocol>(host: &Host<R>) -> f64 {
    host.now_us() as f64 / 1e6
}

/// Opens a recording at the path asked, else `mimu-recording-<unix
/// seconds>.csv` here; its phases (and notes) beside it; with the
/// accelerometer columns where the trackers send accelerations.
fn open_recording(
    asked: Option<&str>,
    names: &[String],
    with_acc: bool,
) -> Result<(String, Box<dyn RecordSink>), mimu_calib::formats::FileError> {
    let path = asked.map_or_else(
        || {
            let stamp = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            format!("mimu-recording-{stamp}.csv")
        },
        str::to_string,
    );
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let create = if with_acc {
        Recorder::create_with_acc
    } else {
        Recorder::create
    };
    let recorder = create(std::path::Path::new(&path), &names).map_err(|e| {
        mimu_calib::formats::FileError::InFile {
            path: path.clone(),
            error: Box::new(e),
        }
    })?;
    Ok((path, Box::new(recorder)))
}

/// The live system over `host` until Ctrl-C: the application, the page,
/// the recording (closed however it ends); then the simulated boards stop.
pub fn run_live<R: Protocol>(
    args: &LiveArgs,
    host: &mut Host<R>,
    up_glob: Vec3,
    web: Option<Web>,
    person: Option<Arc<SimPerson>>,
    names: Vec<String>,
    stop: &Arc<AtomicBool>,
) -> Result<(), Failure> {
    let forward = args
        .forward
        .as_deref()
        .map(crate::calibrate::axis)
        .transpose()?;
    let method = args
        .method
        .as_deref()
        .map(|m| mimu_calib::Method::from_name(m, forward))
        .transpose()
        .map_err(|e| Failure::Usage(format!("--method: {e}")))?;
    // the accelerations come from SlimeVR's trackers only
    let accelerations = args.protocol == WireProtocol::Slimevr;
    let options = LiveOptions {
        method,
        manual: web.is_some(),
        heading: args.heading,
        accelerations,
        shoulder: args.shoulder,
        record: args.record.as_ref().map(|p| p.display().to_string()),
        open: Some(Box::new(move |asked, names| {
            open_recording(asked, names, accelerations)
        })),
    };
    let mut app = LiveApp::new(up_glob, names, options)?;
    let mut vmc = match &args.vmc {
        Some(to) => {
            app.enable_vmc();
            Some(crate::vmc::Sender::open(crate::vmc::target(to, "--vmc")?)?)
        }
        None => None,
    };
    let started = app.start(secs(host)).map_err(Failure::from);
    let result = started.and_then(|()| {
        let shell = Shell {
            web: web.as_ref(),
            person: person.as_deref(),
            vmc: vmc.as_mut(),
        };
        run(&mut app, host, shell, stop)
    });
    let closed = app.close_recording(secs(host));
    say(&mut app, host, person.as_deref());
    stop.store(true, Ordering::SeqCst);
    if let Some(sender) = vmc {
        let (to, behind) = (sender.to(), sender.behind);
        let (sent, failed) = sender.finish();
        println!("VMC: {sent} datagrams sent to {to}, {failed} refused, {behind} dropped behind");
    }
    result.and(closed.map_err(Failure::from))
}

/// What the loop serves besides the terminal.
struct Shell<'a> {
    web: Option<&'a Web>,
    person: Option<&'a SimPerson>,
    vmc: Option<&'a mut crate::vmc::Sender>,
}

fn run<R: Protocol>(
    app: &mut LiveApp,
    host: &mut Host<R>,
    shell: Shell<'_>,
    stop: &AtomicBool,
) -> Result<(), Failure> {
    let Shell {
        web,
        person,
        mut vmc,
    } = shell;
    let mut shown = Instant::now();
    let mut published = Instant::now();
    let mut frame = host.new_frame();
    let mut version = 0;
    let mut truth = person.and_then(super::page::Truth::new);
    while !stop.load(Ordering::SeqCst) {
        app.feed(host, &mut frame, Instant::now() + Duration::from_millis(10))?;
        if let Some(sender) = vmc.as_deref_mut() {
            app.drain_vmc(|bundle| sender.send(bundle));
        }
        if let Some(web) = web {
            for (action, answer) in web.actions.try_iter() {
                let _ = answer.send(app.act(action, secs(host)));
            }
        }
        say(app, host, person);
        if web.is_none()
            && shown.elapsed() > Duration::from_millis(100)
            && let Some(angles) = app.angles()
        {
            shown = Instant::now();
            show(&angles, app.heading_status());
        }
        if let Some(web) = web
            && published.elapsed() > Duration::from_millis(50)
        {
            published = Instant::now();
            version += 1;
            super::page::publish(app, web, version, secs(host), truth.as_mut());
        }
    }
    println!();
    Ok(())
}

/// What the application says: printed; its prompts heard by the
/// simulated person, if there is one.
fn say<R: Protocol>(app: &mut LiveApp, host: &Host<R>, person: Option<&SimPerson>) {
    while let Some(event) = app.poll_event() {
        match event {
            LiveEvent::Said(text) | LiveEvent::Printed(text) => println!("{text}"),
            LiveEvent::Prompted(phase) => {
                if let Some(p) = person {
                    p.hear(phase, host.now_us() as f64);
                }
            }
            LiveEvent::Calibrated => {
                if let Some(p) = person {
                    p.move_freely(host.now_us() as f64);
                }
            }
            _ => {}
        }
    }
}

/// The terminal's status line: the angles, and the heading's.
fn show(angles: &mimu_calib::live::app::LiveAngles, heading: Option<String>) {
    use std::io::Write;
    print!("\r  {angles}   ");
    if let Some(line) = heading {
        print!("| {line}   ");
    }
    let _ = std::io::stdout().flush();
}
