//! # asgism-web
//!
//! `asgism serve`: a local web playground (a scene editor that runs every chosen
//! controller and draws the results as `compare.html` does) and the JSON API it uses,
//! on axum over tokio, with every asset embedded in the binary.
//!
//! ## API
//!
//! | request | answer |
//! |---|---|
//! | `GET /api/scenarios` | `{"scenarios": [names]}`: the bundled scenes (`scenarios/*.toml`, and `scenarios/maps/*.toml` as `maps/NAME`, embedded at build time) |
//! | `GET /api/scenario/{name}` | `{"name", "toml", "file", "map"}`: the TOML text, the effective file (every default filled, a map's `yaml` absolute) as JSON, and the map layer of a map scene ([`asgism_plot::layers::map_layer`], else `null`) |
//! | `GET /api/controllers` | `{"controllers": [every registered name], "compare_default": [what `asgism compare` runs by default]}` |
//! | `POST /api/run` | runs the scenario's own controller (or `controllers`) |
//! | `POST /api/compare` | runs `asgism compare`'s default set (or `controllers`) with the footprint of `asgism compare` (`footprint`, else the scenario's, else 0.2 m) |
//! | `POST /api/run/stream`, `POST /api/compare/stream` | the same runs, answered as they go: NDJSON events (below) |
//! | `POST /api/toml` | the validated scenario as TOML text, `{"name", "toml"}`, which `asgism run` accepts unchanged |
//!
//! A `POST` body is JSON: `{"scenario": TOML text | the file as a JSON object
//! (absent: the built-in paper scenario), "controllers": [names], "overrides":
//! {"dotted.key": value} | ["dotted.key=value"], "footprint": metres,
//! "trajectories": bool}`. Runs answer `{"name", "controllers", "footprint",
//! "elapsed_ms", "runs": [{"controller", "summary"}], "replay"}`, where `summary` is
//! `summary.json`'s content and `replay` the data `compare.html` draws
//! ([`asgism_plot::replay::replay_value`] with [`asgism_plot::layers::add_layers`]: the
//! plan when a planning controller ran, the map of a map scene; omitted with
//! `"trajectories": false`),
//! `"refused": [{"controller", "error"}]` for the controllers that refuse the scenario
//! (e.g. `asg-ism-safe` with an obstacle over the start: a one-line message; the other
//! controllers still run, and only when every one refuses is the answer a 400), and
//! `"warnings": [text]`, the warnings `asgism compare` prints for the scenario and each
//! controller ([`asgism_sim::Scenario::warnings`]: start or goal inside an obstacle, a
//! too-long control period for the switching gain, …). `controllers` and `runs` list
//! the controllers that ran.
//!
//! ## Progress and cancel
//!
//! The `/stream` endpoints check the request exactly as their plain forms (a bad
//! request is still an HTTP error before anything runs) and then answer `200` with
//! `application/x-ndjson`, one JSON object per line:
//!
//! * `{"event": "start", "name", "controllers", "steps": [steps per run], "refused",
//!   "warnings"}`;
//! * `{"event": "progress", "done": [steps done per run], "steps", "elapsed_ms"}`
//!   every 100 ms;
//! * `{"event": "run", "index", "controller", "summary", "replay_run"}` as each run
//!   finishes (`replay_run`: its entry of the replay's `runs`, the path the page draws
//!   at once; omitted with `"trajectories": false`);
//! * last, `{"event": "done", ...}` with the body `/api/compare` would give, except
//!   that the replay's `runs` are `null` and `"replay_runs": "in_run_events"` when the
//!   run events carried them (each run's `replay_run`, by `index`), or
//!   `{"event": "error", "status": 408 | 500, "error": "..."}`.
//!
//! A client that closes the connection cancels the request: its runs stop within a
//! few thousand steps of the next progress line and its place is freed.
//!
//! ## Errors and limits
//!
//! Bad input is HTTP 400 with `{"error": "..."}`, the same one-line message as the
//! CLI (`scenario:3:7: vehicle.m_c: ...`). A body above [`Limits::max_body_bytes`] is
//! 413; work above [`Limits::max_steps`] integration steps or [`Limits::max_rows`]
//! recorded rows per request is 400 before anything runs; more than
//! [`Limits::max_concurrent`] simulating requests at once is 503; a request still
//! running after [`Limits::time_limit`] is 408 (its runs are stopped). Requests read
//! no file but the maps of the bundled map scenes: scene names are looked up among the
//! embedded scenes only, a map scene's map is read from [`MAPS_DIR`] (the source tree
//! the binary was built from), and a scenario whose `map.yaml` is any other file (or an
//! override of `map.yaml`) is 400 before anything is read.
//! The server binds loopback unless told otherwise.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{header, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use asgism_sim::controllers;
use asgism_sim::scenario::{self, file::ScenarioFile, Scenario};

mod request;
mod sim;
mod stream;

use request::{compare_request, load, parse_request, run_request, set_footprint};

include!(concat!(env!("OUT_DIR"), "/scenes.rs"));

const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const APP_CSS: &str = include_str!("../assets/app.css");

/// Footprint radius of `/api/compare` when neither the request nor the scenario
/// gives one (m), as `asgism compare`.
pub const DEFAULT_FOOTPRINT: f64 = 0.2;

/// What one request may cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest request body (bytes). Default 1 MiB.
    pub max_body_bytes: usize,
    /// Largest number of integration steps per request, summed over its controllers.
    /// Default 5 × 10⁶ (the paper scene with six controllers is 3.6 × 10⁵).
    pub max_steps: u64,
    /// Largest number of recorded rows per request, summed over its controllers
    /// (each row is about 170 bytes in memory). Default 5 × 10⁵.
    pub max_rows: u64,
    /// Largest number of requests simulating at once; one more gets 503. Default 4.
    pub max_concurrent: usize,
    /// Wall-clock limit of one request's runs; past it the runs are stopped and the
    /// answer is 408. Default 30 s (the CBF's QP alone takes seconds on the paper
    /// scene).
    pub time_limit: Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_body_bytes: 1 << 20,
            max_steps: 5_000_000,
            max_rows: 500_000,
            max_concurrent: 4,
            time_limit: Duration::from_secs(30),
        }
    }
}

struct AppState {
    limits: Limits,
    permits: Arc<Semaphore>,
}

/// An error answer: a status and a one-line message, sent as `{"error": message}`.
#[derive(Debug)]
struct ApiError {
    status: StatusCode,
    message: String,
}

impl ApiError {
    fn bad(message: impl Into<String>) -> Self {
        ApiError {
            status: StatusCode::BAD_REQUEST,
            message: one_line(&message.into()),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, Json(json!({ "error": self.message }))).into_response()
    }
}

/// Folds white space so a message is one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The router of the playground and the API.
pub fn router(limits: Limits) -> Router {
    let state = Arc::new(AppState {
        limits,
        permits: Arc::new(Semaphore::new(limits.max_concurrent.max(1))),
    });
    Router::new()
        .route("/", get(|| asset("text/html; charset=utf-8", INDEX_HTML)))
        .route(
            "/assets/app.js",
            get(|| asset("text/javascript; charset=utf-8", APP_JS)),
        )
        .route(
            "/assets/app.css",
            get(|| asset("text/css; charset=utf-8", APP_CSS)),
        )
        .route(
            "/assets/replay.js",
            get(|| {
                asset(
                    "text/javascript; charset=utf-8",
                    asgism_plot::replay::REPLAY_JS,
                )
            }),
        )
        .route(
            "/assets/replay.css",
            get(|| asset("text/css; charset=utf-8", asgism_plot::replay::REPLAY_CSS)),
        )
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/api/scenarios", get(list_scenarios))
        .route("/api/scenario/{name}", get(get_scenario))
        .route("/api/controllers", get(list_controllers))
        .route("/api/run", post(post_run))
        .route("/api/compare", post(post_compare))
        .route("/api/run/stream", post(post_run_stream))
        .route("/api/compare/stream", post(post_compare_stream))
        .route("/api/toml", post(post_toml))
        .fallback(|uri: Uri| async move {
            ApiError {
                status: StatusCode::NOT_FOUND,
                message: format!("no such page: {}", uri.path()),
            }
        })
        .layer(DefaultBodyLimit::max(limits.max_body_bytes))
        .with_state(state)
}

async fn asset(content_type: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
        .into_response()
}

/// Grid nodes of the plans `plan-track` and `asg-ism-safe` build that the server keeps
/// for reuse ([`asgism_nav::set_plan_cache`]): 2 × 10⁶ nodes, about 72 MB (the paper
/// scene's plans are 2.9 × 10⁵ nodes each: `cargo run --release -p asgism-web
/// --example plan_nodes`). A kept plan is reused only for the same
/// obstacles, goal, grid and plan parameters, where it is the plan a new build gives
/// bit for bit; so moving the start within the grid or running again skips the build.
pub const PLAN_CACHE_NODES: usize = 2_000_000;

/// Serves [`router`] on `listener` until the process ends (and keeps recent plans,
/// [`PLAN_CACHE_NODES`]).
pub async fn serve(listener: tokio::net::TcpListener, limits: Limits) -> std::io::Result<()> {
    asgism_nav::set_plan_cache(PLAN_CACHE_NODES);
    axum::serve(listener, router(limits)).await
}

/// The listen backlog of [`bind`]: room for this many connections the server has not
/// accepted yet (the kernel caps it at `net.core.somaxconn`, 4096 by default since
/// Linux 5.4).
pub const LISTEN_BACKLOG: u32 = 4096;

/// A listener on `addr` with a [`LISTEN_BACKLOG`] backlog. (`tokio::net::TcpListener::bind`
/// listens with 128, as the standard library: a burst of more connections than that
/// while the server is busy overflows the queue, Linux answers with SYN cookies and
/// then resets the connections whose cookies it cannot honour, so the clients get no
/// HTTP answer at all.)
pub async fn bind(addr: SocketAddr) -> std::io::Result<tokio::net::TcpListener> {
    let socket = if addr.is_ipv4() {
        tokio::net::TcpSocket::new_v4()?
    } else {
        tokio::net::TcpSocket::new_v6()?
    };
    socket.set_reuseaddr(true)?;
    socket.bind(addr)?;
    socket.listen(LISTEN_BACKLOG)
}

/// Binds `host:port` (port 0: any free port), calls `on_ready` with the bound address
/// and serves on a tokio runtime of two worker threads (simulations run on blocking
/// threads, at most [`Limits::max_concurrent`] requests at once).
pub fn serve_blocking(
    host: &str,
    port: u16,
    limits: Limits,
    on_ready: impl FnOnce(SocketAddr),
) -> std::io::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(async {
        // Each address of `host` in turn, as `TcpListener::bind` does.
        let mut last = std::io::Error::new(
            std::io::ErrorKind::AddrNotAvailable,
            format!("{host}: no address to listen on"),
        );
        let mut listener = None;
        for addr in tokio::net::lookup_host((host, port)).await? {
            match bind(addr).await {
                Ok(l) => {
                    listener = Some(l);
                    break;
                }
                Err(e) => last = e,
            }
        }
        let listener = listener.ok_or(last)?;
        on_ready(listener.local_addr()?);
        asgism_nav::set_plan_cache(PLAN_CACHE_NODES);
        tokio::task::spawn_blocking(prepare_paper_plans);
        serve(listener, limits).await
    })
}

/// Builds the plans of the controllers that plan ([`Descriptor::builds_plan`](
/// controllers::Descriptor::builds_plan): `plan-track`, `asg-ism-safe`) for the page's
/// first scene (the paper scene as `/api/compare` runs it), so that they are kept before
/// the first Run.
/// The same plans a request would build (see [`PLAN_CACHE_NODES`]).
fn prepare_paper_plans() {
    let Ok(mut sc) = scenario::from_str(scenario::PAPER_TOML, "built-in paper scenario", &[])
    else {
        return;
    };
    if set_footprint(&mut sc, DEFAULT_FOOTPRINT).is_err() {
        return;
    }
    for d in controllers::descriptors().filter(|d| d.builds_plan) {
        if let Ok(one) = sc.with_controller(d.name) {
            drop(one.controller());
        }
    }
}

async fn list_scenarios() -> Json<Value> {
    Json(json!({ "scenarios": BUNDLED.iter().map(|(n, _)| *n).collect::<Vec<_>>() }))
}

async fn list_controllers() -> Json<Value> {
    Json(json!({
        "controllers": controllers::names(),
        "compare_default": controllers::compare_default(),
    }))
}

async fn get_scenario(Path(name): Path<String>) -> Result<Json<Value>, ApiError> {
    let Some((name, src)) = BUNDLED.iter().find(|(n, _)| *n == name) else {
        let shown: String = name.chars().take(80).collect();
        return Err(ApiError {
            status: StatusCode::NOT_FOUND,
            message: format!(
                "scenario {shown:?}: no such bundled scenario; known: {}",
                BUNDLED
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    };
    let file = format!("scenarios/{name}.toml");
    let sc = scenario::from_str_at(src, &file, &[], Some(std::path::Path::new(MAPS_DIR))).map_err(
        |e| ApiError {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            message: e.to_string(),
        },
    )?;
    Ok(Json(json!({
        "name": name,
        "toml": src,
        "file": serde_json::to_value(&sc.file).unwrap_or(Value::Null),
        "map": asgism_plot::layers::map_layer(&sc),
    })))
}

async fn post_run(
    State(st): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let req = parse_request(body)?;
    let (sc, names) = run_request(&req)?;
    let job = prepare(&st, sc, names, req.trajectories.unwrap_or(true))?;
    simulate(&st, job).await
}

async fn post_compare(
    State(st): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let req = parse_request(body)?;
    let (sc, names) = compare_request(&req)?;
    let job = prepare(&st, sc, names, req.trajectories.unwrap_or(true))?;
    simulate(&st, job).await
}

async fn post_run_stream(
    State(st): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let req = parse_request(body)?;
    let (sc, names) = run_request(&req)?;
    let job = prepare(&st, sc, names, req.trajectories.unwrap_or(true))?;
    Ok(stream::respond(st.limits, job))
}

async fn post_compare_stream(
    State(st): State<Arc<AppState>>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let req = parse_request(body)?;
    let (sc, names) = compare_request(&req)?;
    let job = prepare(&st, sc, names, req.trajectories.unwrap_or(true))?;
    Ok(stream::respond(st.limits, job))
}

async fn post_toml(body: Result<Bytes, BytesRejection>) -> Result<Json<Value>, ApiError> {
    let req = parse_request(body)?;
    let sc = load(&req)?;
    let text = toml::to_string(&sc.file)
        .map_err(|e| ApiError::bad(format!("scenario: cannot write TOML: {e}")))?;
    Ok(Json(json!({ "name": sc.name, "toml": text })))
}

/// Sets a flag when dropped: the client went away or the time limit passed.
pub(crate) struct CancelOnDrop(pub(crate) Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// A request's runs, checked against the work caps, with its place among the
/// [`Limits::max_concurrent`] simulating requests.
pub(crate) struct Job {
    sc: Scenario,
    /// The controllers that run, in the request's order.
    names: Vec<String>,
    scenarios: Vec<Scenario>,
    /// The controllers that refused the scenario (e.g. `asg-ism-safe` with the start
    /// inside its keep-out distance): `(name, one-line message)`; the others still run.
    refused: Vec<(String, String)>,
    /// The scenario's warnings ([`Scenario::warnings`] of the scenario and of each
    /// controller's), as `asgism compare` prints them, without repeats.
    warnings: Vec<String>,
    trajectories: bool,
    permit: OwnedSemaphorePermit,
}

impl Job {
    /// Runs the request's controllers ([`sim::run_all`]) on this (blocking) thread,
    /// holding the request's place until the runs have really stopped.
    pub(crate) fn run(
        self,
        cancel: &AtomicBool,
        deadline: Instant,
        watch: Option<&sim::Watch<'_>>,
    ) -> Option<Value> {
        let Job {
            sc,
            names,
            scenarios,
            refused,
            warnings,
            trajectories,
            permit,
        } = self;
        let _permit = permit;
        let mut out = sim::run_all(
            &sc,
            &names,
            &scenarios,
            cancel,
            deadline,
            trajectories,
            watch,
        )?;
        out["refused"] = refused_value(&refused);
        out["warnings"] = json!(warnings);
        Some(out)
    }
}

/// The `refused` list of an answer: `[{"controller", "error"}]`.
pub(crate) fn refused_value(refused: &[(String, String)]) -> Value {
    Value::Array(
        refused
            .iter()
            .map(|(n, e)| json!({ "controller": n, "error": e }))
            .collect(),
    )
}

/// The checks every simulating request passes before anything runs: the controllers
/// build on the scenario, the steps and rows caps (400) and a free place (503).
fn prepare(
    st: &AppState,
    sc: Scenario,
    names: Vec<String>,
    trajectories: bool,
) -> Result<Job, ApiError> {
    let lim = st.limits;
    // A controller that refuses the scenario gets a refused row; the others run. Only
    // when every one refuses is the request refused (with the first message).
    let mut ran = Vec::new();
    let mut scenarios = Vec::new();
    let mut refused = Vec::new();
    let mut warnings = sc.warnings();
    for n in names {
        match sc.with_controller(&n) {
            Ok(one) => {
                for w in one.warnings() {
                    if !warnings.contains(&w) {
                        warnings.push(w);
                    }
                }
                ran.push(n);
                scenarios.push(one);
            }
            Err(e) => refused.push((n, one_line(&format!("{e}")))),
        }
    }
    if ran.is_empty() {
        let first = refused.first().map(|(_, e)| e.clone()).unwrap_or_default();
        return Err(ApiError::bad(first));
    }
    let names = ran;
    // The work is known before anything runs.
    let steps: u64 = scenarios.iter().map(|s| s.sim.n_steps() as u64).sum();
    let rows: u64 = scenarios
        .iter()
        .map(|s| s.sim.n_steps() as u64 / s.record_every.max(1) as u64 + 2)
        .sum();
    if steps > lim.max_steps {
        return Err(ApiError::bad(format!(
            "simulation: {} s at dt = {} s is {} steps × {} controller(s) = {steps} steps; \
             this server runs at most {} steps per request (raise simulation.dt, lower \
             simulation.duration or run fewer controllers)",
            sc.sim.duration,
            sc.sim.dt,
            sc.sim.n_steps(),
            names.len(),
            lim.max_steps
        )));
    }
    if rows > lim.max_rows {
        return Err(ApiError::bad(format!(
            "simulation.record_period = {} s: {rows} recorded rows for {} controller(s); this \
             server records at most {} rows per request (raise simulation.record_period)",
            sc.file.simulation.record_period,
            names.len(),
            lim.max_rows
        )));
    }
    let permit = st
        .permits
        .clone()
        .try_acquire_owned()
        .map_err(|_| busy(&lim))?;
    Ok(Job {
        sc,
        names,
        scenarios,
        refused,
        warnings,
        trajectories,
        permit,
    })
}

/// The 503 answer.
fn busy(lim: &Limits) -> ApiError {
    ApiError {
        status: StatusCode::SERVICE_UNAVAILABLE,
        message: format!(
            "server busy: {} requests are simulating; try again shortly",
            lim.max_concurrent
        ),
    }
}

/// The 408 message.
fn time_limit_message(lim: &Limits) -> String {
    format!(
        "time limit: the runs took longer than {} s and were stopped (shorten \
         simulation.duration, raise simulation.dt or run fewer controllers)",
        lim.time_limit.as_secs_f64()
    )
}

async fn simulate(st: &AppState, job: Job) -> Result<Json<Value>, ApiError> {
    let lim = st.limits;
    let cancel = Arc::new(AtomicBool::new(false));
    let _guard = CancelOnDrop(cancel.clone());
    let started = Instant::now();
    let deadline = started + lim.time_limit;
    let flag = cancel.clone();
    let task = tokio::task::spawn_blocking(move || job.run(&flag, deadline, None));
    let timed_out = || ApiError {
        status: StatusCode::REQUEST_TIMEOUT,
        message: time_limit_message(&lim),
    };
    match tokio::time::timeout(lim.time_limit, task).await {
        Err(_) => {
            cancel.store(true, Ordering::Relaxed);
            Err(timed_out())
        }
        Ok(Err(e)) => Err(ApiError {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            message: format!("the simulation failed: {e}"),
        }),
        Ok(Ok(None)) => Err(timed_out()),
        Ok(Ok(Some(mut v))) => {
            v["elapsed_ms"] = json!(started.elapsed().as_secs_f64() * 1000.0);
            Ok(Json(v))
        }
    }
}
