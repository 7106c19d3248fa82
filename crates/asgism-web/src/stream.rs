//! The `/stream` endpoints: a request's runs answered as they go, as NDJSON lines
//! (see the crate documentation), cancelled when the client goes away.

use std::convert::Infallible;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::body::{Body, Bytes};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use serde_json::{json, Value};
use tokio::sync::mpsc;

use crate::sim::Watch;
use crate::{time_limit_message, CancelOnDrop, Job, Limits};

/// How often a progress line is sent. It is also how soon a closed connection is
/// noticed (writing to it fails), so how soon a cancelled request stops.
pub const PROGRESS_PERIOD: Duration = Duration::from_millis(100);

/// The body: lines from the producer task. Dropping it (the client went away) makes
/// the producer's next send fail, which cancels the runs.
struct Lines(mpsc::Receiver<Bytes>);

impl futures_core::Stream for Lines {
    type Item = Result<Bytes, Infallible>;

    fn poll_next(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Self::Item>> {
        self.0.poll_recv(cx).map(|o| o.map(Ok))
    }
}

fn line(v: &Value) -> Bytes {
    let mut b = v.to_string().into_bytes();
    b.push(b'\n');
    Bytes::from(b)
}

/// Starts `job` and answers with its stream of events.
pub(crate) fn respond(limits: Limits, job: Job) -> Response {
    let (tx, rx) = mpsc::channel::<Bytes>(16);
    tokio::spawn(produce(limits, job, tx));
    (
        StatusCode::OK,
        [
            (header::CONTENT_TYPE, "application/x-ndjson"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        Body::from_stream(Lines(rx)),
    )
        .into_response()
}

async fn produce(lim: Limits, job: Job, tx: mpsc::Sender<Bytes>) {
    let cancel = Arc::new(AtomicBool::new(false));
    // Returning early (the client is gone) stops the runs.
    let _guard = CancelOnDrop(cancel.clone());
    let started = Instant::now();
    let deadline = started + lim.time_limit;
    let steps: Vec<usize> = job.scenarios.iter().map(|s| s.sim.n_steps()).collect();
    let done: Arc<Vec<AtomicUsize>> = Arc::new(steps.iter().map(|_| AtomicUsize::new(0)).collect());
    let start = json!({
        "event": "start",
        "name": job.sc.name,
        "controllers": job.names,
        "steps": steps,
        "refused": crate::refused_value(&job.refused),
        "warnings": job.warnings,
    });
    if tx.send(line(&start)).await.is_err() {
        return;
    }
    let (ev_tx, mut ev_rx) = mpsc::unbounded_channel::<Value>();
    let flag = cancel.clone();
    let done_runs = done.clone();
    let names = job.names.clone();
    let task = tokio::task::spawn_blocking(move || {
        let finished = |i: usize, r: &asgism_sim::RunResult, entry: Option<&Value>| {
            let mut ev = json!({
                "event": "run",
                "index": i,
                "controller": names[i],
                "summary": r.summary,
            });
            if let Some(e) = entry {
                ev["replay_run"] = e.clone();
            }
            let _ = ev_tx.send(ev);
        };
        let watch = Watch {
            done: &done_runs,
            finished: &finished,
        };
        job.run(&flag, deadline, Some(&watch))
    });
    tokio::pin!(task);
    let mut tick = tokio::time::interval_at(
        tokio::time::Instant::now() + PROGRESS_PERIOD,
        PROGRESS_PERIOD,
    );
    let progress = |done: &[AtomicUsize]| {
        json!({
            "event": "progress",
            "done": done.iter().map(|d| d.load(Ordering::Relaxed)).collect::<Vec<_>>(),
            "steps": steps,
            "elapsed_ms": started.elapsed().as_secs_f64() * 1000.0,
        })
    };
    let outcome = loop {
        tokio::select! {
            r = &mut task => break r,
            Some(v) = ev_rx.recv() => {
                if tx.send(line(&v)).await.is_err() {
                    return;
                }
            }
            _ = tick.tick() => {
                if tx.send(line(&progress(&done))).await.is_err() {
                    return;
                }
            }
        }
    };
    // Runs that finished just before the end.
    while let Ok(v) = ev_rx.try_recv() {
        if tx.send(line(&v)).await.is_err() {
            return;
        }
    }
    let last = match outcome {
        Ok(Some(mut v)) => {
            v["event"] = json!("done");
            // Each run's replay entry went out with its `run` event; the answer does not
            // send them again (about 85 kB a run on the paper scene).
            if let Some(runs) = v.pointer_mut("/replay/runs").and_then(Value::as_array_mut) {
                runs.iter_mut().for_each(|r| *r = Value::Null);
                v["replay_runs"] = json!("in_run_events");
            }
            v["elapsed_ms"] = json!(started.elapsed().as_secs_f64() * 1000.0);
            v
        }
        Ok(None) => json!({
            "event": "error",
            "status": StatusCode::REQUEST_TIMEOUT.as_u16(),
            "error": time_limit_message(&lim),
        }),
        Err(e) => json!({
            "event": "error",
            "status": StatusCode::INTERNAL_SERVER_ERROR.as_u16(),
            "error": format!("the simulation failed: {e}"),
        }),
    };
    let _ = tx.send(line(&last)).await;
}
