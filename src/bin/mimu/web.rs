//! The live system's web page: one HTML page (no external assets), the
//! state as JSON (`/state`) and as Server-Sent Events (`/events`), and the
//! buttons' actions (`POST /action/...`), over tiny_http.

use std::io::Write;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::Failure;

/// The page, with its script and WebGL drawing inline.
const PAGE: &str = include_str!("web/index.html");

/// A button pressed on the page: the live application's.
pub use mimu_calib::live::app::Action;

/// An action and where its answer goes: `Ok(message)` or `Err(why not)`.
pub type Request = (Action, mpsc::Sender<Result<String, String>>);

/// The state the page shows: its JSON and a version that grows with
/// every change.
#[derive(Default)]
pub struct Shared {
    pub json: String,
    pub version: u64,
}

/// The server, running on its own thread until `stop`.
pub struct Web {
    pub addr: SocketAddr,
    pub shared: Arc<Mutex<Shared>>,
    pub actions: mpsc::Receiver<Request>,
}

/// A header of the constant `name` and `value` used here (always valid).
fn header(name: &'static str, value: &'static str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes())
        .expect("the constant headers are valid")
}

/// Starts serving on `addr`.
pub fn serve(addr: &str, stop: Arc<AtomicBool>) -> Result<Web, Failure> {
    let server =
        tiny_http::Server::http(addr).map_err(|e| Failure::Input(format!("--web {addr}: {e}")))?;
    let local = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| Failure::Input(format!("--web {addr}: not an IP address")))?;
    let shared = Arc::new(Mutex::new(Shared::default()));
    let (tx, actions) = mpsc::channel::<Request>();
    let state = Arc::clone(&shared);
    std::thread::spawn(move || {
        while !stop.load(Ordering::SeqCst) {
            let request = match server.recv_timeout(Duration::from_millis(100)) {
                Ok(Some(r)) => r,
                Ok(None) => continue,
                Err(_) => break,
            };
            let (state, tx, stop) = (Arc::clone(&state), tx.clone(), Arc::clone(&stop));
            std::thread::spawn(move || handle(request, &state, &tx, &stop));
        }
    });
    Ok(Web {
        addr: local,
        shared,
        actions,
    })
}

fn json_response(status: u16, body: String) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    tiny_http::Response::from_string(body)
        .with_status_code(status)
        .with_header(header("Content-Type", "application/json"))
        .with_header(header("Cache-Control", "no-store"))
}

fn handle(
    request: tiny_http::Request,
    state: &Mutex<Shared>,
    tx: &mpsc::Sender<Request>,
    stop: &AtomicBool,
) {
    use tiny_http::Method;
    let url = request.url().to_string();
    let method = request.method().clone();
    let result = match (method, url.as_str()) {
        (Method::Get, "/" | "/index.html") => request.respond(
            tiny_http::Response::from_string(PAGE)
                .with_header(header("Content-Type", "text/html; charset=utf-8")),
        ),
        // no icon: an empty answer, not a 404 that browsers log as an error
        (Method::Get, "/favicon.ico") => {
            request.respond(tiny_http::Response::empty(tiny_http::StatusCode(204)))
        }
        (Method::Get, "/state") => {
            let json = state.lock().map(|s| s.json.clone()).unwrap_or_default();
            request.respond(json_response(200, json))
        }
        (Method::Get, "/events") => {
            events(request, state, stop);
            Ok(())
        }
        (Method::Post, path) if path.starts_with("/action/") => {
            let action = match &path["/action/".len()..] {
                "npose" => Some(Action::NPose),
                "tpose" => Some(Action::TPose),
                "record" => Some(Action::RecordStart),
                "stop" => Some(Action::RecordStop),
                _ => None,
            };
            let (status, body) = match action {
                None => (404, r#"{"ok":false,"error":"no such action"}"#.to_string()),
                Some(action) => {
                    let (answer_tx, answer) = mpsc::channel();
                    let reply = tx
                        .send((action, answer_tx))
                        .ok()
                        .and_then(|()| answer.recv_timeout(Duration::from_secs(3)).ok());
                    match reply {
                        Some(Ok(message)) => (
                            200,
                            serde_json::json!({"ok": true, "message": message}).to_string(),
                        ),
                        Some(Err(error)) => (
                            409,
                            serde_json::json!({"ok": false, "error": error}).to_string(),
                        ),
                        None => (
                            503,
                            r#"{"ok":false,"error":"the live system did not answer"}"#.to_string(),
                        ),
                    }
                }
            };
            request.respond(json_response(status, body))
        }
        _ => request.respond(tiny_http::Response::from_string("not found").with_status_code(404)),
    };
    let _ = result; // a browser that went away
}

/// Server-Sent Events: the state whenever it changes, at most 20 times a
/// second, until the page goes or the program stops.
fn events(request: tiny_http::Request, state: &Mutex<Shared>, stop: &AtomicBool) {
    let mut out = request.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: keep-alive\r\n\r\n";
    if out
        .write_all(head.as_bytes())
        .and_then(|()| out.flush())
        .is_err()
    {
        return;
    }
    let mut seen = u64::MAX;
    while !stop.load(Ordering::SeqCst) {
        let (version, json) = match state.lock() {
            Ok(s) => (
                s.version,
                if s.version == seen {
                    String::new()
                } else {
                    s.json.clone()
                },
            ),
            Err(_) => return,
        };
        let message = if version == seen {
            ": keep-alive\n\n".to_string()
        } else {
            format!("data: {json}\n\n")
        };
        seen = version;
        if out
            .write_all(message.as_bytes())
            .and_then(|()| out.flush())
            .is_err()
        {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}
