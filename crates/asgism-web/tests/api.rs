//! The JSON API of `asgism serve` against a real server on 127.0.0.1:0: every
//! endpoint, the CLI's one-line messages as HTTP 400, and the limits (body cap,
//! steps and rows caps, concurrency limit, time limit), after each of which the
//! server keeps serving.

use std::net::SocketAddr;
use std::time::Duration;

use asgism_sim::controllers;
use asgism_sim::scenario::{self, PAPER_TOML};
use asgism_web::Limits;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

// The limits (a module of this test binary, not a binary of its own).
#[path = "api/limits.rs"]
mod limits;

async fn start(limits: Limits) -> SocketAddr {
    let l = asgism_web::bind("127.0.0.1:0".parse().unwrap())
        .await
        .unwrap();
    let addr = l.local_addr().unwrap();
    tokio::spawn(asgism_web::serve(l, limits));
    addr
}

fn head(method: &str, path: &str, len: usize) -> String {
    format!(
        "{method} {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n\
         Content-Length: {len}\r\nConnection: close\r\n\r\n"
    )
}

fn split(resp: &[u8]) -> (u16, String) {
    let text = String::from_utf8_lossy(resp).into_owned();
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no status line in {text:?}"));
    let body = text
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    (status, body)
}

/// One request on a fresh connection: status and body.
async fn request(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(addr).await.unwrap();
    s.write_all(head(method, path, body.len()).as_bytes())
        .await
        .unwrap();
    s.write_all(body).await.unwrap();
    let mut resp = Vec::new();
    s.read_to_end(&mut resp).await.unwrap();
    split(&resp)
}

async fn post(addr: SocketAddr, path: &str, body: &Value) -> (u16, Value) {
    let (st, b) = request(addr, "POST", path, body.to_string().as_bytes()).await;
    (
        st,
        serde_json::from_str(&b).unwrap_or_else(|e| panic!("{e}: {b}")),
    )
}

async fn get(addr: SocketAddr, path: &str) -> (u16, String) {
    request(addr, "GET", path, b"").await
}

fn error_of(v: &Value) -> &str {
    v["error"]
        .as_str()
        .unwrap_or_else(|| panic!("no error in {v}"))
}

/// `summary.json` of a local run, as the server's text would parse.
fn local_summary(sc: &scenario::Scenario) -> Value {
    let r = asgism_sim::run(sc, asgism_sim::RunOptions::default());
    let mut v: Value = serde_json::from_str(&serde_json::to_string(&r.summary).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("mean_update_ns");
    v
}

fn without_timing(v: &Value) -> Value {
    let mut v = v.clone();
    v.as_object_mut().unwrap().remove("mean_update_ns");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lists_pages_and_assets() {
    let a = start(Limits::default()).await;
    let (st, b) = get(a, "/api/scenarios").await;
    assert_eq!(st, 200);
    let v: Value = serde_json::from_str(&b).unwrap();
    let names: Vec<&str> = v["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        names.contains(&"paper") && names.contains(&"cluttered"),
        "{names:?}"
    );
    let (st, b) = get(a, "/api/controllers").await;
    assert_eq!(st, 200);
    let v: Value = serde_json::from_str(&b).unwrap();
    assert_eq!(v["controllers"], json!(controllers::names()));
    assert_eq!(v["compare_default"], json!(controllers::compare_default()));
    let (st, b) = get(a, "/").await;
    assert_eq!(st, 200);
    assert!(b.contains("asgism playground") && b.contains("/assets/app.js"));
    let (st, b) = get(a, "/assets/replay.js").await;
    assert_eq!((st, b.as_str()), (200, asgism_plot::replay::REPLAY_JS));
    for p in ["/assets/app.js", "/assets/app.css", "/assets/replay.css"] {
        assert_eq!(get(a, p).await.0, 200, "{p}");
    }
    let (st, b) = get(a, "/nothing/here").await;
    assert_eq!(st, 404);
    assert!(b.contains("no such page: /nothing/here"), "{b}");
}

/// Bundled scenes by name; anything else, path traversals included, is 404 with the
/// list of known names (and no file is read: the scenes are compiled in).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bundled_scenarios_only() {
    let a = start(Limits::default()).await;
    let (st, b) = get(a, "/api/scenario/paper").await;
    assert_eq!(st, 200);
    let v: Value = serde_json::from_str(&b).unwrap();
    assert_eq!(v["toml"], PAPER_TOML);
    assert_eq!(v["file"]["name"], "paper");
    assert_eq!(v["file"]["obstacles"].as_array().unwrap().len(), 3);
    let (st, _) = get(a, "/api/scenario/narrow-passage").await;
    assert_eq!(st, 200);
    for bad in [
        "..%2F..%2FCargo",
        "..%2Fscenarios%2Fpaper",
        "%2e%2e",
        "paper.toml",
        "%2Fetc%2Fpasswd",
        "nope",
    ] {
        let (st, b) = get(a, &format!("/api/scenario/{bad}")).await;
        assert_eq!(st, 404, "{bad}: {b}");
        let v: Value = serde_json::from_str(&b).unwrap();
        assert!(
            error_of(&v).contains("no such bundled scenario; known: "),
            "{v}"
        );
    }
    let (st, _) = get(a, "/api/scenario/../../Cargo.toml").await;
    assert_eq!(st, 404);
}

/// `/api/run` gives the summary of `asgism run` (all but the measured update time),
/// for the scenario as TOML text, as the JSON file, and by default.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn run_gives_the_cli_summary() {
    let a = start(Limits::default()).await;
    let want = local_summary(&scenario::paper());
    let (st, by_text) = post(
        a,
        "/api/run",
        &json!({ "scenario": PAPER_TOML, "trajectories": false }),
    )
    .await;
    assert_eq!(st, 200, "{by_text}");
    assert_eq!(by_text["controllers"], json!(["asg-ism/full-state"]));
    assert_eq!(without_timing(&by_text["runs"][0]["summary"]), want);
    assert!(by_text.get("replay").is_none());
    let file = serde_json::to_value(&scenario::paper().file).unwrap();
    let (st, by_json) = post(a, "/api/run", &json!({ "scenario": file })).await;
    assert_eq!(st, 200, "{by_json}");
    assert_eq!(without_timing(&by_json["runs"][0]["summary"]), want);
    assert_eq!(by_json["replay"]["format"], "asgism-replay/1");
    let (st, by_default) = post(a, "/api/run", &json!({})).await;
    assert_eq!(st, 200);
    assert_eq!(without_timing(&by_default["runs"][0]["summary"]), want);
    // Overrides, as `--set`, in both forms.
    let sc = scenario::from_str(
        PAPER_TOML,
        "x",
        &[("simulation.duration".into(), "5".into())],
    )
    .unwrap();
    let want5 = local_summary(&sc);
    for ov in [
        json!({ "simulation.duration": 5 }),
        json!(["simulation.duration=5"]),
    ] {
        let (st, v) = post(a, "/api/run", &json!({ "overrides": ov })).await;
        assert_eq!(st, 200, "{v}");
        assert_eq!(without_timing(&v["runs"][0]["summary"]), want5);
    }
}

/// `/api/compare` runs every controller by default, with compare's footprint, and
/// returns the trajectories for the replay.
/// The unmodelled effects of issue 16 (`[plant.hysteresis]`, `[plant.friction]`,
/// `[plant.actuator]`, `[sensors.encoder]`) are honoured as by `asgism run`: a scenario
/// with each (and with all) through `/api/run` gives the summary of
/// `asgism_sim::run`, which differs from the run without them.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn effects_are_honoured_as_by_the_cli() {
    let a = start(Limits::default()).await;
    let plain = local_summary(
        &scenario::from_str(
            PAPER_TOML,
            "x",
            &[("simulation.duration".into(), "8".into())],
        )
        .unwrap(),
    );
    let tables = [
        "[plant.actuator]\ntime_constant = 0.02\n",
        "[plant.hysteresis]\nk = 4.0\n",
        "[plant.friction]\ncoulomb = 0.2\n",
        "[sensors.encoder]\ncounts = 512\n",
        "[plant.actuator]\ntime_constant = 0.01\nrate_limit = 200.0\n\
         [plant.friction]\ncoulomb = 0.1\n[sensors.encoder]\ncounts = 1024\n",
    ];
    for t in tables {
        let text = format!("{PAPER_TOML}\n{t}");
        let sets = [("simulation.duration".to_string(), "8".to_string())];
        let sc = scenario::from_str(&text, "x", &sets).unwrap();
        let want = local_summary(&sc);
        assert_ne!(want, plain, "{t}: the effect changes the run");
        let (st, v) = post(
            a,
            "/api/run",
            &json!({ "scenario": text, "overrides": { "simulation.duration": 8 },
                     "trajectories": false }),
        )
        .await;
        assert_eq!(st, 200, "{v}");
        assert_eq!(without_timing(&v["runs"][0]["summary"]), want, "{t}");
        // And as the JSON file (the page's form).
        let file = serde_json::to_value(&sc.file).unwrap();
        let (st, v) = post(
            a,
            "/api/run",
            &json!({ "scenario": file, "trajectories": false }),
        )
        .await;
        assert_eq!(st, 200, "{v}");
        assert_eq!(
            without_timing(&v["runs"][0]["summary"]),
            want,
            "{t} as JSON"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn compare_runs_every_controller() {
    let a = start(Limits::default()).await;
    let (st, v) = post(
        a,
        "/api/compare",
        &json!({ "overrides": { "simulation.duration": 4 } }),
    )
    .await;
    assert_eq!(st, 200, "{v}");
    let all = controllers::compare_default();
    assert_eq!(v["controllers"], json!(all));
    assert_eq!(v["footprint"], json!(asgism_web::DEFAULT_FOOTPRINT));
    let runs = v["replay"]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), all.len());
    for (r, n) in runs.iter().zip(&all) {
        assert_eq!(r["label"], *n);
        assert!(r["frames"]["t"].as_array().unwrap().len() > 100);
    }
    assert_eq!(v["replay"]["scene"]["footprint_radius"], json!(0.2));
    let (st, v) = post(
        a,
        "/api/compare",
        &json!({ "controllers": ["smc", "apf"], "footprint": 0.3,
                 "overrides": { "simulation.duration": 2 }, "trajectories": false }),
    )
    .await;
    assert_eq!(st, 200, "{v}");
    assert_eq!(v["runs"][0]["controller"], "smc");
    assert_eq!(v["runs"][1]["controller"], "apf");
    assert_eq!(v["footprint"], json!(0.3));
}

/// Malformed input of every kind: HTTP 400 with one line, the CLI's message where
/// the CLI has one.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_is_400_with_the_cli_message() {
    let a = start(Limits::default()).await;
    let cli = |src: &str| {
        scenario::from_str(src, "scenario", &[])
            .unwrap_err()
            .to_string()
    };
    for src in [
        "[vehicle\nm_c = 1",
        "[vehicle]\nm_c = -1\n",
        "[vehicle]\nfoo = 1\n",
        "[simulation]\ndt = 0\n",
        "[[obstacles]]\nkind = \"blob\"\n",
    ] {
        let (st, v) = post(a, "/api/run", &json!({ "scenario": src })).await;
        assert_eq!(st, 400, "{src}");
        assert_eq!(error_of(&v), cli(src), "{src}");
        assert!(!error_of(&v).contains('\n'));
    }
    let overridden = scenario::from_str(
        PAPER_TOML,
        "built-in paper scenario",
        &[("vehicle.mass".into(), "3".into())],
    )
    .unwrap_err()
    .to_string();
    let (st, v) = post(
        a,
        "/api/run",
        &json!({ "overrides": { "vehicle.mass": 3 } }),
    )
    .await;
    assert_eq!((st, error_of(&v)), (400, overridden.as_str()));
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({ "scenario": { "vehicle": { "foo": 1 } } }),
            "scenario: vehicle.foo: unknown field `foo`",
        ),
        (
            json!({ "scenario": { "vehicle": { "m_c": 0 } } }),
            "scenario: vehicle.m_c = 0: must be",
        ),
        (json!({ "scenario": 3 }), "scenario: expected TOML text"),
        (
            json!({ "controllers": ["nope"] }),
            "controllers: nope: unknown controller; known: ",
        ),
        (
            json!({ "controllers": ["apf", "apf"] }),
            "controllers: apf is listed twice",
        ),
        (json!({ "controllers": [] }), "controllers: expected a list"),
        (
            json!({ "footprint": -1 }),
            "footprint -1: must be a finite number ≥ 0 (m)",
        ),
        (
            json!({ "overrides": ["novalue"] }),
            "overrides: novalue: expected \"KEY=VALUE\"",
        ),
        (
            json!({ "overrides": 7 }),
            "overrides: 7: expected an object",
        ),
        (
            json!({ "bogus": 1 }),
            "request body: bogus: unknown field `bogus`",
        ),
        (
            json!({ "trajectories": "yes" }),
            "request body: trajectories: invalid type",
        ),
    ];
    for (body, start) in cases {
        let (st, v) = post(a, "/api/compare", &body).await;
        assert_eq!(st, 400, "{body}: {v}");
        assert!(error_of(&v).starts_with(start), "{body}: {}", error_of(&v));
    }
    let (st, b) = request(a, "POST", "/api/run", b"{not json").await;
    assert_eq!(st, 400);
    assert!(b.contains("request body: key must be a string"), "{b}");
    // The server still answers.
    assert_eq!(get(a, "/api/controllers").await.0, 200);
}

/// A long run (3 × 10⁶ steps, several seconds)
fn long_run() -> Value {
    json!({ "controllers": ["asg-ism/look-ahead"], "trajectories": false,
            "overrides": { "simulation.duration": 3000 } })
}

/// Reads a streamed run's answer until a progress line shows steps done: the hook
/// that the run holds its place (no sleep racing the server).
async fn running(s: &mut TcpStream) {
    let mut seen = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        let n = s.read(&mut buf).await.unwrap();
        assert!(n > 0, "stream ended: {}", String::from_utf8_lossy(&seen));
        seen.extend_from_slice(&buf[..n]);
        let text = String::from_utf8_lossy(&seen);
        if text.contains("\"event\":\"progress\"") && !text.contains("\"done\":[0]") {
            return;
        }
    }
}

/// The exported TOML is accepted by `asgism run` unchanged and is the scene sent.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn toml_export_round_trips() {
    let a = start(Limits::default()).await;
    let (_, b) = get(a, "/api/scenario/paper").await;
    let mut file: Value = serde_json::from_str::<Value>(&b).unwrap()["file"].clone();
    file["obstacles"][1]["center"] = json!([3.5, 4.25]);
    file["start"]["heading"] = json!(0.5);
    let (st, v) = post(a, "/api/toml", &json!({ "scenario": file })).await;
    assert_eq!(st, 200, "{v}");
    let text = v["toml"].as_str().unwrap();
    let sc = scenario::from_str(text, "exported.toml", &[]).unwrap();
    assert_eq!(serde_json::to_value(&sc.file).unwrap(), file);
    let (st, v) = post(
        a,
        "/api/toml",
        &json!({ "scenario": "[goal]\nx = 1\ny = 'a'\n" }),
    )
    .await;
    assert_eq!(st, 400);
    assert!(error_of(&v).starts_with("scenario:3:"), "{v}");
}

/// The body of a chunked HTTP/1.1 answer.
fn dechunk(body: &str) -> String {
    let mut out = String::new();
    let mut rest = body;
    while let Some((size, tail)) = rest.split_once("\r\n") {
        let Ok(n) = usize::from_str_radix(size.trim(), 16) else {
            break;
        };
        if n == 0 || tail.len() < n {
            break;
        }
        out.push_str(&tail[..n]);
        rest = tail[n..].strip_prefix("\r\n").unwrap_or(&tail[n..]);
    }
    out
}

/// The events of a `/stream` answer.
async fn stream_events(addr: SocketAddr, path: &str, body: &Value) -> (u16, Vec<Value>) {
    let (st, b) = request(addr, "POST", path, body.to_string().as_bytes()).await;
    if st != 200 {
        return (st, vec![serde_json::from_str(&b).unwrap()]);
    }
    let events = dechunk(&b)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    (st, events)
}

/// `/api/compare/stream`: a start line, progress lines, one line per finished run with
/// the summary `/api/compare` gives, and last the whole `/api/compare` answer.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stream_sends_progress_runs_and_the_answer() {
    let a = start(Limits::default()).await;
    let req = json!({ "controllers": ["cbf", "asg-ism/look-ahead", "dwa"],
                      "overrides": { "simulation.duration": 20 } });
    let (st, ev) = stream_events(a, "/api/compare/stream", &req).await;
    assert_eq!(st, 200, "{ev:?}");
    assert_eq!(ev[0]["event"], "start");
    assert_eq!(
        ev[0]["controllers"],
        json!(["cbf", "asg-ism/look-ahead", "dwa"])
    );
    assert_eq!(ev[0]["steps"], json!([20000, 20000, 20000]));
    let last = ev.last().unwrap();
    assert_eq!(last["event"], "done", "{last}");
    let (st, plain) = post(a, "/api/compare", &req).await;
    assert_eq!(st, 200);
    let runs: Vec<&Value> = ev.iter().filter(|e| e["event"] == "run").collect();
    assert_eq!(runs.len(), 3);
    for r in &runs {
        let i = r["index"].as_u64().unwrap() as usize;
        assert_eq!(r["controller"], plain["runs"][i]["controller"]);
        assert_eq!(
            without_timing(&r["summary"]),
            without_timing(&plain["runs"][i]["summary"])
        );
    }
    // The same scene; the paths are not sent twice: the answer's runs are null and
    // say where they went (the run events, checked below).
    assert_eq!(last["replay"]["scene"], plain["replay"]["scene"]);
    assert_eq!(last["replay_runs"], "in_run_events", "{last}");
    assert_eq!(last["replay"]["runs"], json!([null, null, null]));
    assert_eq!(plain.get("replay_runs"), None);
    // Each run's event carries its replay entry (the page draws that path at once):
    // the frames of the final answer.
    for r in &runs {
        let i = r["index"].as_u64().unwrap() as usize;
        assert_eq!(r["replay_run"]["label"], plain["controllers"][i]);
        assert_eq!(
            r["replay_run"]["frames"], plain["replay"]["runs"][i]["frames"],
            "run {i}"
        );
    }
    for p in ev.iter().filter(|e| e["event"] == "progress") {
        for (d, n) in p["done"].as_array().unwrap().iter().zip([20000u64; 3]) {
            assert!(d.as_u64().unwrap() <= n, "{p}");
        }
    }
    // Bad input is still a plain HTTP error, before anything streams.
    let (st, ev) = stream_events(
        a,
        "/api/run/stream",
        &json!({ "overrides": { "vehicle.m_c": -1 } }),
    )
    .await;
    assert_eq!(st, 400, "{ev:?}");
    assert!(error_of(&ev[0]).contains("vehicle.m_c"), "{}", ev[0]);
}

/// Past the time limit a stream ends with an error event carrying 408 and the message.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stream_time_limit_is_an_error_event() {
    let a = start(Limits {
        time_limit: Duration::from_millis(300),
        ..Limits::default()
    })
    .await;
    let (st, ev) = stream_events(a, "/api/run/stream", &long_run()).await;
    assert_eq!(st, 200);
    let last = ev.last().unwrap();
    assert_eq!(last["event"], "error", "{last}");
    assert_eq!(last["status"], 408);
    assert!(last["error"]
        .as_str()
        .unwrap()
        .starts_with("time limit: the runs took longer than 0.3 s"));
}

/// Closing a stream cancels its runs: with one place, a run of 3 × 10⁷ steps (minutes)
/// is started, shown to be running by a progress line, and the connection closed; the
/// place is then free again long before that run could have ended.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn closing_a_stream_cancels_its_runs() {
    let a = start(Limits {
        max_concurrent: 1,
        max_steps: 100_000_000,
        max_rows: 100_000_000,
        time_limit: Duration::from_secs(3600),
        ..Limits::default()
    })
    .await;
    let body = json!({ "controllers": ["asg-ism/look-ahead"], "trajectories": false,
                       "overrides": { "simulation.duration": 30000,
                                      "simulation.record_period": 100 } })
    .to_string();
    let mut s = TcpStream::connect(a).await.unwrap();
    s.write_all(format!("{}{body}", head("POST", "/api/run/stream", body.len())).as_bytes())
        .await
        .unwrap();
    running(&mut s).await;
    // The place is taken while it runs.
    let small = json!({ "trajectories": false, "overrides": { "simulation.duration": 0.5 } });
    let (st, v) = post(a, "/api/run", &small).await;
    assert_eq!(st, 503, "{v}");
    drop(s);
    let mut freed = false;
    for _ in 0..200 {
        tokio::time::sleep(Duration::from_millis(50)).await;
        if post(a, "/api/run", &small).await.0 == 200 {
            freed = true;
            break;
        }
    }
    assert!(freed, "the runs of the closed stream were not stopped");
}

/// An obstacle over the start: `asg-ism-safe` (which must start outside its keep-out
/// distance) gets a refused row with its one-line message, the other controllers run,
/// and the CLI's warning (start inside an obstacle) comes with the answer, in the plain
/// and the streamed forms; a request whose every controller refuses is a 400.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refusing_controller_gets_a_row_and_the_warnings_come_along() {
    let a = start(Limits::default()).await;
    let src = format!(
        "{PAPER_TOML}\n[[obstacles]]\nkind = \"circle\"\ncenter = [-8.0, -5.0]\nradius = 0.5\n"
    );
    let body = json!({ "scenario": src, "controllers": ["smc", "asg-ism-safe", "apf"],
                       "overrides": { "simulation.duration": 1 } });
    let (st, v) = post(a, "/api/compare", &body).await;
    assert_eq!(st, 200, "{v}");
    assert_eq!(v["controllers"], json!(["smc", "apf"]));
    assert_eq!(v["runs"].as_array().unwrap().len(), 2);
    let refused = v["refused"].as_array().unwrap();
    assert_eq!(refused.len(), 1, "{v}");
    assert_eq!(refused[0]["controller"], "asg-ism-safe");
    let msg = refused[0]["error"].as_str().unwrap();
    assert!(msg.contains("asg-ism-safe") && !msg.contains('\n'), "{msg}");
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    // As `asgism compare` warns: with its footprint.
    let mut sc = scenario::from_str(&src, "scenario", &[]).unwrap();
    sc.scene.footprint_radius = asgism_web::DEFAULT_FOOTPRINT;
    assert!(
        warnings
            .iter()
            .any(|w| w.starts_with("start = (-8, -5) is inside obstacles[3]")),
        "{warnings:?}"
    );
    for w in sc.warnings() {
        assert!(warnings.contains(&w.as_str()), "{w} in {warnings:?}");
    }
    let (st, events) = stream_events(a, "/api/compare/stream", &body).await;
    assert_eq!(st, 200);
    assert_eq!(events[0]["refused"], v["refused"]);
    assert_eq!(events[0]["warnings"], v["warnings"]);
    let last = events.last().unwrap();
    assert_eq!(last["event"], "done", "{last}");
    assert_eq!(last["refused"], v["refused"]);
    let (st, v) = post(
        a,
        "/api/compare",
        &json!({ "scenario": src, "controllers": ["asg-ism-safe"] }),
    )
    .await;
    assert_eq!(st, 400, "{v}");
    assert!(error_of(&v).contains("asg-ism-safe"));
}
