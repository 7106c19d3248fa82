//! `asgism serve`: the local web playground and its JSON API (see `asgism_web`).

use crate::UserError;
use anyhow::{Context, Result};
use clap::Args;
use std::io::Write as _;
use std::time::Duration;

/// Arguments of `asgism serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Address to listen on. Anything but loopback exposes the server to the network.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Port to listen on (0: any free port, printed at start).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Largest number of requests simulating at once (one more gets HTTP 503).
    #[arg(long, default_value_t = 4, value_name = "N")]
    pub max_concurrent: usize,
    /// Wall-clock limit of one request's runs, in seconds (past it: HTTP 408).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub time_limit: f64,
}

/// Runs the subcommand (until the process is stopped).
pub fn main(args: ServeArgs) -> Result<()> {
    if args.max_concurrent == 0 {
        return Err(UserError("--max-concurrent 0: must be at least 1".into()).into());
    }
    if !(args.time_limit.is_finite() && args.time_limit > 0.0 && args.time_limit <= 3600.0) {
        return Err(UserError(format!(
            "--time-limit {}: must be a number of seconds in (0, 3600]",
            args.time_limit
        ))
        .into());
    }
    let loopback = matches!(args.host.as_str(), "127.0.0.1" | "::1" | "localhost")
        || args.host.starts_with("127.");
    if !loopback {
        eprintln!(
            "warning: --host {}: not a loopback address; anyone who can reach it can run simulations here",
            args.host
        );
    }
    let limits = asgism_web::Limits {
        max_concurrent: args.max_concurrent,
        time_limit: Duration::from_secs_f64(args.time_limit),
        ..asgism_web::Limits::default()
    };
    asgism_web::serve_blocking(&args.host, args.port, limits, |addr| {
        println!("asgism serve: listening on http://{addr}/ (Ctrl-C to stop)");
        let _ = std::io::stdout().flush();
    })
    .with_context(|| format!("cannot serve on {}:{}", args.host, args.port))
}
