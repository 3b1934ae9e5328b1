//! `signbot soak`: many performances back to back through the node's service. It starts
//! `signbot serve --record DIR` as a child process on a DDS domain of its own and, in real
//! time, measures the control loop (rate and late ticks from `/diagnostics`) while one client
//! floods `~/perform_sign` at 1 kHz; then switches the node to fast mode (its `fast`
//! parameter), sends random requests (signs, sentences, fingerspelled words, random speeds;
//! every tenth stopped partway through `~/stop`), switches back and measures the loop again.
//! It reports whether every request was answered, the node's resident memory after a tenth of
//! the run and at its end, the loop before and after, and whether the bag holds one message
//! per tick on every tick topic. Run it in a private network namespace (DDS).

use super::Ctx;
use anyhow::{bail, Context, Result};
use clap::Args;
use ros2_client::ParameterValue;
use signbot::ros::{watch_loop, ClientOptions, Flood, LoopSample, NodeClient};
use signbot::train::rng::Rng;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct SoakArgs {
    /// Performances to request.
    #[arg(long, default_value_t = 1000)]
    performances: usize,
    /// The bag folder the node records into (must not exist).
    #[arg(long)]
    record: PathBuf,
    /// Seed of the random requests.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// DDS domain of the node and the client.
    #[arg(long, default_value_t = 61)]
    domain: u16,
    /// Seconds of real-time loop measurement before and after the soak.
    #[arg(long, default_value_t = 10.0)]
    window: f64,
    /// Rate (Hz) of the request flood during each real-time measurement.
    #[arg(long, default_value_t = 1000.0)]
    flood_hz: f64,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
}

/// The node under test, killed if the soak ends early.
struct NodeProcess {
    child: Child,
    log: mpsc::Receiver<String>,
}

impl Drop for NodeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl NodeProcess {
    fn start(ctx_args: &[String], domain: u16, record: &Path) -> Result<Self> {
        let exe = std::env::current_exe().context("finding signbot's own binary")?;
        let mut child = Command::new(exe)
            .args(ctx_args)
            .args(["serve", "--record"])
            .arg(record)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("RUST_LOG", "info")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("starting signbot serve")?;
        let mut line = String::new();
        let mut stdout = BufReader::new(child.stdout.take().expect("piped"));
        stdout.read_line(&mut line)?;
        if line.trim() != "ready" {
            bail!("the node did not start: {line}");
        }
        let (tx, log) = mpsc::channel();
        let stderr = child.stderr.take().expect("piped");
        std::thread::spawn(move || {
            for l in BufReader::new(stderr).lines().map_while(Result::ok) {
                let _ = tx.send(l);
            }
        });
        Ok(NodeProcess { child, log })
    }

    /// Resident memory (KiB), from /proc.
    fn rss_kib(&self) -> Result<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))?;
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .context("no VmRSS in /proc/PID/status")
    }

    /// Stops the node as Ctrl-C does and returns the ticks its recorder says it wrote.
    fn finish(mut self) -> Result<u64> {
        // SAFETY: kill(2) on our own child's pid.
        unsafe {
            libc::kill(self.child.id() as i32, libc::SIGINT);
        }
        let status = self.child.wait()?;
        if !status.success() {
            bail!("the node exited with {status}");
        }
        let ticks = self
            .log
            .try_iter()
            .filter_map(|l| {
                let rest = l.split("bag of ").nth(1)?;
                rest.split(' ').next()?.parse::<u64>().ok()
            })
            .last()
            .context("the node did not report its bag")?;
        Ok(ticks)
    }
}

/// A random request: a sign, a sentence, a spelled word or a sign and a word, at a random speed.
fn request(rng: &mut Rng, signs: &[&str]) -> (Vec<String>, f64) {
    let sign = |rng: &mut Rng| signs[rng.below(signs.len())].to_string();
    let word = |rng: &mut Rng| {
        let n = 2 + rng.below(4);
        (0..n)
            .map(|_| ((b'A' + rng.below(26) as u8) as char).to_string())
            .collect::<Vec<_>>()
            .join("-")
    };
    let tokens = match rng.below(4) {
        0 => vec![sign(rng)],
        1 => (0..2 + rng.below(2)).map(|_| sign(rng)).collect(),
        2 => vec![word(rng)],
        _ => vec![sign(rng), word(rng)],
    };
    let speed = (5.0 + rng.below(16) as f64) / 10.0;
    (tokens, speed)
}

/// The real-time loop while a client floods the node with requests.
#[derive(serde::Serialize)]
struct LoopCheck {
    /// Median, lowest and highest of the loop rates `/diagnostics` reported (Hz).
    rate_hz: [f64; 3],
    /// Late ticks during the window.
    overruns: u64,
    /// Ticks the reports span.
    ticks: u64,
    /// Reports received.
    reports: usize,
    flood: Flood,
}

/// Measures the loop for `window` while `client` floods the node at `hz`.
fn loop_check(
    client: &NodeClient,
    opts: &ClientOptions,
    window: f64,
    hz: f64,
) -> Result<LoopCheck> {
    let watch_opts = opts.clone();
    let span = Duration::from_secs_f64(window);
    let watcher = std::thread::spawn(move || watch_loop(&watch_opts, span));
    let flood = client
        .flood(&["father".to_string()], hz, (window * hz).round() as usize)
        .context("flooding the node")?;
    let samples: Vec<LoopSample> = watcher
        .join()
        .map_err(|_| anyhow::anyhow!("the diagnostics reader panicked"))??;
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        bail!("no control-loop report on /diagnostics within {window} s");
    };
    let mut rates: Vec<f64> = samples.iter().map(|s| s.rate_hz).collect();
    rates.sort_by(f64::total_cmp);
    Ok(LoopCheck {
        rate_hz: [rates[rates.len() / 2], rates[0], rates[rates.len() - 1]],
        overruns: last.overruns - first.overruns,
        ticks: last.tick - first.tick,
        reports: samples.len(),
        flood,
    })
}

/// What the soak measured.
#[derive(serde::Serialize)]
struct Figures {
    performances: usize,
    answered: usize,
    performed: usize,
    stopped: usize,
    failed: Vec<String>,
    rss_kib_at_tenth: u64,
    rss_kib_at_end: u64,
    rss_growth_percent: f64,
    ticks: u64,
    bag_messages: Vec<(String, u64)>,
    wall_s: f64,
    loop_before: LoopCheck,
    loop_after: LoopCheck,
}

impl SoakArgs {
    pub fn run(self, _ctx: &Ctx) -> Result<()> {
        if !(self.window.is_finite() && self.window > 0.0 && self.window <= 3600.0) {
            bail!(
                "--window: must be more than 0 and at most 3600 s, got {}",
                self.window
            );
        }
        if !(self.flood_hz.is_finite() && self.flood_hz > 0.0 && self.flood_hz <= 10_000.0) {
            bail!(
                "--flood-hz: must be more than 0 and at most 10000, got {}",
                self.flood_hz
            );
        }
        if self.record.exists() {
            bail!(
                "{}: already exists; the soak records a new bag",
                self.record.display()
            );
        }
        let node = NodeProcess::start(&[], self.domain, &self.record)?;
        let opts = ClientOptions {
            domain_id: Some(self.domain),
            discovery_timeout: Duration::from_secs(60),
            timeout: Duration::from_secs(120),
            ..ClientOptions::default()
        };
        let mut client = NodeClient::connect(&opts, "soak_client")?;
        let before = loop_check(&client, &opts, self.window, self.flood_hz)
            .context("measuring the loop before the soak")?;
        client.set_parameter("fast", ParameterValue::Boolean(true))?;
        // A second client stops requests after a delay it is sent.
        let (stop_tx, stop_rx) = mpsc::channel::<Duration>();
        let stopper = NodeClient::connect(&opts, "soak_stopper")?;
        let stopping = std::thread::spawn(move || {
            for delay in stop_rx {
                std::thread::sleep(delay);
                let _ = stopper.stop();
            }
        });
        let signs = ["above", "snow", "father", "mother", "yes"];
        let mut rng = Rng::new(self.seed);
        let start = Instant::now();
        let (mut answered, mut performed, mut stopped) = (0, 0, 0);
        let mut failed = Vec::new();
        let mut rss_tenth = 0;
        let tenth = (self.performances / 10).max(1);
        for i in 0..self.performances {
            let (tokens, speed) = request(&mut rng, &signs);
            if i % 10 == 9 {
                stop_tx.send(Duration::from_millis(2 + rng.below(20) as u64))?;
            }
            let r = client
                .perform(&tokens, speed)
                .with_context(|| format!("request {} ({tokens:?} at {speed})", i + 1))?;
            answered += 1;
            if r.success {
                performed += 1;
            } else if r.message.starts_with("stopped after") {
                stopped += 1;
            } else {
                failed.push(format!("{tokens:?} at {speed}: {}", r.message));
            }
            if i + 1 == tenth {
                rss_tenth = node.rss_kib()?;
            }
        }
        let rss_end = node.rss_kib()?;
        let wall_s = start.elapsed().as_secs_f64();
        drop(stop_tx);
        let _ = stopping.join();
        client.set_parameter("fast", ParameterValue::Boolean(false))?;
        let after = loop_check(&client, &opts, self.window, self.flood_hz)
            .context("measuring the loop after the soak")?;
        drop(client);
        let ticks = node.finish()?;
        let bag_messages = bag_counts(&self.record)?;
        let figures = Figures {
            performances: self.performances,
            answered,
            performed,
            stopped,
            failed,
            rss_kib_at_tenth: rss_tenth,
            rss_kib_at_end: rss_end,
            rss_growth_percent: 100.0 * (rss_end as f64 - rss_tenth as f64) / rss_tenth as f64,
            ticks,
            bag_messages,
            wall_s,
            loop_before: before,
            loop_after: after,
        };
        if self.json {
            println!("{}", serde_json::to_string_pretty(&figures)?);
        } else {
            println!(
                "{} performances in {:.0} s: {} answered ({} performed, {} stopped, {} failed); node RSS {} KiB after {tenth}, {} KiB at the end ({:+.1}%); {} ticks",
                figures.performances,
                figures.wall_s,
                figures.answered,
                figures.performed,
                figures.stopped,
                figures.failed.len(),
                figures.rss_kib_at_tenth,
                figures.rss_kib_at_end,
                figures.rss_growth_percent,
                figures.ticks
            );
            for (topic, n) in &figures.bag_messages {
                println!("  {topic}: {n} messages");
            }
            for (when, c) in [
                ("before", &figures.loop_before),
                ("after", &figures.loop_after),
            ] {
                println!(
                    "  real-time loop {when}: {:.2} Hz median ({:.2}–{:.2}) over {} ticks, {} late; flood of {} requests at {} Hz: {} answered ({} performed, {} busy, {} other), {} unanswered",
                    c.rate_hz[0],
                    c.rate_hz[1],
                    c.rate_hz[2],
                    c.ticks,
                    c.overruns,
                    c.flood.sent,
                    self.flood_hz,
                    c.flood.answered,
                    c.flood.performed,
                    c.flood.busy,
                    c.flood.other.len(),
                    c.flood.unanswered
                );
            }
        }
        Ok(())
    }
}

/// Messages per topic from the bag's metadata.yaml.
fn bag_counts(dir: &Path) -> Result<Vec<(String, u64)>> {
    let path = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    let meta: serde_yaml::Value = serde_yaml::from_str(&text)?;
    let topics = meta["rosbag2_bagfile_information"]["topics_with_message_count"]
        .as_sequence()
        .context("metadata.yaml lists no topics")?;
    Ok(topics
        .iter()
        .filter_map(|t| {
            Some((
                t["topic_metadata"]["name"].as_str()?.to_owned(),
                t["message_count"].as_u64()?,
            ))
        })
        .collect())
}
