//! A load generator: `clients` threads posting the same grasp request over loopback,
//! measuring throughput and latency (`opendexgrasp serve bench`).

use std::time::{Duration, Instant};

use serde::Serialize;

/// What a load run measured.
#[derive(Debug, Clone, Serialize)]
pub struct LoadReport {
    /// Concurrent clients.
    pub clients: usize,
    /// Requests sent.
    pub requests: usize,
    /// Answered 200.
    pub ok: usize,
    /// Answered 429 (queue full).
    pub rejected: usize,
    /// Other answers and transport errors.
    pub failed: usize,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// 200 answers per second.
    pub ok_per_s: f64,
    /// Median latency of the 200 answers, milliseconds.
    pub p50_ms: f64,
    /// 99th percentile latency of the 200 answers, milliseconds.
    pub p99_ms: f64,
}

/// Posts `body` to `url` `requests` times from `clients` threads (each request on its own
/// connection, as independent clients would).
pub fn run_load(url: &str, body: &str, clients: usize, requests: usize) -> LoadReport {
    let clients = clients.max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let started = Instant::now();
    let results: Vec<(u16, Duration)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..clients)
            .map(|_| {
                s.spawn(|| {
                    let agent = ureq::AgentBuilder::new()
                        .timeout(Duration::from_secs(600))
                        .build();
                    let mut out = Vec::new();
                    while next.fetch_add(1, std::sync::atomic::Ordering::SeqCst) < requests {
                        let t = Instant::now();
                        let status = match agent
                            .post(url)
                            .set("content-type", "application/json")
                            .send_string(body)
                        {
                            Ok(r) => {
                                let code = r.status();
                                // Read the whole answer: latency includes the transfer.
                                let _ = r.into_string();
                                code
                            }
                            Err(ureq::Error::Status(code, _)) => code,
                            Err(_) => 0,
                        };
                        out.push((status, t.elapsed()));
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a load client thread panicked"))
            .collect()
    });
    let wall_s = started.elapsed().as_secs_f64();
    let mut ok_ms: Vec<f64> = results
        .iter()
        .filter(|(s, _)| *s == 200)
        .map(|(_, d)| d.as_secs_f64() * 1e3)
        .collect();
    ok_ms.sort_by(f64::total_cmp);
    let pct = |q: f64| -> f64 {
        if ok_ms.is_empty() {
            return f64::NAN;
        }
        let i = ((ok_ms.len() as f64 * q).ceil() as usize).clamp(1, ok_ms.len()) - 1;
        ok_ms[i]
    };
    let ok = ok_ms.len();
    let rejected = results.iter().filter(|(s, _)| *s == 429).count();
    LoadReport {
        clients,
        requests: results.len(),
        ok,
        rejected,
        failed: results.len() - ok - rejected,
        wall_s,
        ok_per_s: ok as f64 / wall_s,
        p50_ms: pct(0.50),
        p99_ms: pct(0.99),
    }
}
