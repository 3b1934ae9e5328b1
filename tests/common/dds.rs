//! Helpers for the tests that open DDS participants: the network-namespace guard and a
//! `signbot serve` child process.

use super::root;
use signbot::interfaces::signbot::PerformSignResponse;
use signbot::ros::{self, ClientOptions};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// True inside a network namespace whose only interface is loopback.
pub fn isolated() -> bool {
    let ifaces: Vec<String> = std::fs::read_dir("/sys/class/net")
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    let ok = ifaces == ["lo"];
    if !ok {
        super::skip(&format!(
            "DDS tests run only in a private network namespace (./scripts/test makes one; interfaces here: {ifaces:?})"
        ));
    }
    ok
}

/// Starts `cmd` on DDS `domain` and waits for the "ready" line it prints once its topics
/// exist.
pub fn start_ready(
    mut cmd: Command,
    domain: u16,
    what: &str,
) -> (Child, BufReader<std::process::ChildStdout>) {
    let mut child = cmd
        .env("ROS_DOMAIN_ID", domain.to_string())
        .current_dir(root())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    stdout.read_line(&mut line).unwrap();
    assert_eq!(line.trim(), "ready", "{what} did not start");
    (child, stdout)
}

/// A `signbot serve` child process on its own DDS domain, killed on drop.
pub struct Node {
    child: Child,
    /// Its DDS domain.
    pub domain: u16,
    _stdout: BufReader<std::process::ChildStdout>,
}

impl Node {
    /// The node built with this crate's features.
    pub fn start(domain: u16, extra: &[&str], config: Option<&Path>) -> Node {
        Node::start_binary(
            Path::new(env!("CARGO_BIN_EXE_signbot")),
            domain,
            extra,
            config,
        )
    }

    /// The node of the binary `bin` (another build of signbot, e.g. for another ROS
    /// distribution).
    pub fn start_binary(bin: &Path, domain: u16, extra: &[&str], config: Option<&Path>) -> Node {
        let mut cmd = Command::new(bin);
        if let Some(c) = config {
            cmd.arg("--config").arg(c);
        }
        cmd.arg("serve").args(extra).stderr(Stdio::null());
        let (child, stdout) = start_ready(cmd, domain, "node");
        Node {
            child,
            domain,
            _stdout: stdout,
        }
    }

    /// Client options for this node's domain, with generous timeouts.
    pub fn client(&self) -> ClientOptions {
        ClientOptions {
            domain_id: Some(self.domain),
            discovery_timeout: Duration::from_secs(20),
            timeout: Duration::from_secs(120),
            ..ClientOptions::default()
        }
    }

    /// Calls `perform_sign` with `signs` at `speed`.
    pub fn perform(&self, signs: &[&str], speed: f64) -> PerformSignResponse {
        let signs: Vec<String> = signs.iter().map(|s| s.to_string()).collect();
        ros::call_perform(&self.client(), &signs, speed).unwrap()
    }

    /// Asks the node to perform `signs` until it stops answering "not ready" (the robot's
    /// joint states have not reached it yet), for at most 30 s.
    pub fn perform_when_ready(&self, signs: &[&str]) -> PerformSignResponse {
        let deadline = std::time::Instant::now() + Duration::from_secs(30);
        loop {
            let r = self.perform(signs, 1.0);
            if !r.message.contains("not ready") {
                return r;
            }
            assert!(std::time::Instant::now() < deadline, "never ready: {r:?}");
        }
    }
}

/// A peer process started by [`start_peer`]: stopped by [`Peer::stop`], and killed on drop
/// if its test fails first, so that no peer outlives its test.
pub struct Peer {
    child: Option<Child>,
    out: Option<BufReader<std::process::ChildStdout>>,
}

/// [`start_ready`], the process kept in a [`Peer`].
pub fn start_peer(cmd: Command, domain: u16, what: &str) -> Peer {
    let (child, out) = start_ready(cmd, domain, what);
    Peer {
        child: Some(child),
        out: Some(out),
    }
}

impl Peer {
    /// Sends `signal`, waits for the peer to exit successfully and returns the JSON object
    /// of its last stdout line (its summary).
    pub fn stop(mut self, signal: i32, what: &str) -> serde_json::Value {
        let (mut child, mut out) = (self.child.take().unwrap(), self.out.take().unwrap());
        // SAFETY: kill(2) on our own child's pid.
        unsafe {
            libc::kill(child.id() as i32, signal);
        }
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut out, &mut rest).unwrap();
        let status = child.wait().unwrap();
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut e, &mut err);
        }
        assert!(status.success(), "{what}: {err}");
        let last = rest.trim().lines().last().unwrap_or("");
        serde_json::from_str(last).unwrap_or_else(|e| panic!("{what}: {e}: {rest}"))
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs the peer process `cmd` on DDS `domain` and parses the one JSON line it prints;
/// `what` names it in failures.
pub fn run_peer(mut cmd: Command, domain: u16, what: &str) -> serde_json::Value {
    let out = cmd
        .env("ROS_DOMAIN_ID", domain.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{what}: {e}: {}", String::from_utf8_lossy(&out.stdout)))
}
