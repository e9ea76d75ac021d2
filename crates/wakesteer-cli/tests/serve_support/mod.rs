//! `wakesteer serve` as the ROSCO tests run it (`cli_serve.rs`, `rosco_discon.rs`): spawned on
//! a free port, its endpoint read from its first stderr line, the rest of stderr collected.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;

/// A running server.
pub struct Serve {
    pub child: Child,
    /// The bound REP endpoint (`tcp://127.0.0.1:PORT`).
    pub endpoint: String,
    /// The rest of stderr, once the server has exited.
    pub stderr: JoinHandle<String>,
}

/// Starts `wakesteer serve <study> --zmq tcp://127.0.0.1:0 --mode <mode> --timeout-s 60 --json
/// --log <log>`.
pub fn spawn(bin: &str, study: &str, mode: &str, log: &Path) -> Serve {
    let mut child = Command::new(bin)
        .args(["serve", study, "--zmq", "tcp://127.0.0.1:0", "--mode", mode])
        .args(["--timeout-s", "60", "--json", "--log"])
        .arg(log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("wakesteer serve");
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    let endpoint = line
        .split("listening on ")
        .nth(1)
        .unwrap_or_else(|| panic!("no endpoint in `{line}`"))
        .trim()
        .to_string();
    let stderr = std::thread::spawn(move || {
        let mut rest = String::new();
        for l in stderr.lines() {
            rest.push_str(&l.unwrap());
            rest.push('\n');
        }
        rest
    });
    Serve {
        child,
        endpoint,
        stderr,
    }
}
