//! `opendexgrasp serve`: the HTTP inference service and web viewer (`odg-serve`);
//! `serve bench`: its throughput and latency under concurrent clients on loopback.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;

/// Flags of `serve`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Sub>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand, Debug)]
enum Sub {
    /// Requests/s and p50/p99 latency of POST /v1/grasps with concurrent clients on loopback
    /// (starts its own service on a free port).
    Bench(BenchArgs),
}

/// Flags of the service.
#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Checkpoint folder (model.safetensors + model.json); default models/default.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Address to listen on. Only loopback addresses unless --allow-remote.
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// Listen on a non-loopback address (the service has no authentication).
    #[arg(long)]
    allow_remote: bool,
    /// Requests in inference at once.
    #[arg(long, default_value_t = 2)]
    max_concurrency: usize,
    /// Requests allowed to wait for an inference slot; more are answered 429.
    #[arg(long, default_value_t = 32)]
    queue: usize,
    /// Largest request body in bytes (413 beyond).
    #[arg(long, default_value_t = 16 << 20)]
    max_body_bytes: usize,
    /// Largest uploaded mesh in bytes (413 beyond).
    #[arg(long, default_value_t = 8 << 20)]
    max_mesh_bytes: usize,
    /// Most grasps per request.
    #[arg(long, default_value_t = 64)]
    max_grasps: usize,
    /// Time limit of a grasp request in seconds (503 while waiting, 504 while running).
    #[arg(long, default_value_t = 60.0)]
    timeout_s: f64,
    /// A dataset folder (`opendexgrasp dataset build`) for the viewer's dataset tab.
    #[arg(long)]
    dataset: Option<PathBuf>,
    /// Async worker threads (inference runs on the blocking pool, bounded by --max-concurrency).
    #[arg(long, default_value_t = 2)]
    workers: usize,
}

/// Flags of `serve bench`.
#[derive(clap::Args, Debug)]
struct BenchArgs {
    /// Checkpoint folder; default models/default.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Concurrent clients.
    #[arg(long, default_value_t = 16)]
    clients: usize,
    /// Requests in all.
    #[arg(long, default_value_t = 200)]
    requests: usize,
    /// Built-in object of every request.
    #[arg(long, default_value = "mug/000")]
    object: String,
    /// Instruction of every request.
    #[arg(long, default_value = "pour water from the mug")]
    instruction: String,
    /// Grasps per request.
    #[arg(short = 'n', long = "num", default_value_t = 1)]
    num: usize,
    /// Inference slots of the service.
    #[arg(long, default_value_t = 2)]
    max_concurrency: usize,
    /// Queue of the service (16 clients fit in the default).
    #[arg(long, default_value_t = 32)]
    queue: usize,
    /// Write the figures as JSON here too.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn model_dir(model: &Option<PathBuf>) -> PathBuf {
    model
        .clone()
        .unwrap_or_else(|| odg_core::paths::repo_root().join("models/default"))
}

fn timeout(seconds: f64) -> anyhow::Result<Duration> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 86_400.0) {
        anyhow::bail!("--timeout-s {seconds}: expected a number of seconds in (0, 86400]");
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// Runs `serve` or `serve bench`.
pub fn run(a: Args) -> anyhow::Result<()> {
    match a.command {
        Some(Sub::Bench(b)) => bench(b),
        None => serve(a.run),
    }
}

fn serve(a: RunArgs) -> anyhow::Result<()> {
    let mut config = odg_serve::ServeConfig::new(model_dir(&a.model));
    config.addr = a.addr;
    config.allow_remote = a.allow_remote;
    config.max_concurrency = a.max_concurrency;
    config.queue = a.queue;
    config.max_body_bytes = a.max_body_bytes;
    config.max_mesh_bytes = a.max_mesh_bytes;
    config.max_grasps = a.max_grasps;
    config.request_timeout = timeout(a.timeout_s)?;
    config.dataset_dir = a.dataset.clone();
    let server = odg_serve::Server::bind(config).context("starting the service")?;
    // The first line is what scripts wait for; it names the real port (for --addr ...:0).
    println!(
        "serving on http://{} (viewer at /, API under /v1, /openapi.json); Ctrl-C stops",
        server.local_addr()
    );
    server.run_until_ctrl_c(a.workers).context("serving")?;
    Ok(())
}

fn bench(b: BenchArgs) -> anyhow::Result<()> {
    let mut config = odg_serve::ServeConfig::new(model_dir(&b.model));
    config.addr = "127.0.0.1:0".parse().expect("literal address");
    config.max_concurrency = b.max_concurrency;
    config.queue = b.queue;
    config.request_timeout = Duration::from_secs(600);
    let handle = odg_serve::Server::bind(config)
        .context("starting the service")?
        .spawn(2)
        .context("starting the service")?;
    let url = format!("{}/v1/grasps", handle.url());
    let body = serde_json::json!({
        "object": {"id": b.object},
        "instruction": b.instruction,
        "n": b.num,
        "seed": 0,
    })
    .to_string();
    // One request first: it meshes and renders the object into the cache, which every
    // request of the run then shares (what a long-running service does).
    let warm = odg_serve::bench::run_load(&url, &body, 1, 1);
    if warm.ok != 1 {
        anyhow::bail!("the warm-up request to {url} was not answered 200 ({warm:?})");
    }
    let report = odg_serve::bench::run_load(&url, &body, b.clients, b.requests);
    println!(
        "{} clients, {} requests of {} grasp(s) on {}: {} ok, {} answered 429, {} failed in {:.2} s -> {:.2} requests/s, p50 {:.1} ms, p99 {:.1} ms (--max-concurrency {}, --queue {})",
        report.clients,
        report.requests,
        b.num,
        b.object,
        report.ok,
        report.rejected,
        report.failed,
        report.wall_s,
        report.ok_per_s,
        report.p50_ms,
        report.p99_ms,
        b.max_concurrency,
        b.queue
    );
    if let Some(p) = &b.json {
        std::fs::write(p, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    handle.stop().context("stopping the service")?;
    Ok(())
}
