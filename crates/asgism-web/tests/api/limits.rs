//! The limits of `asgism serve` (steps and rows caps, body cap, concurrency limit,
//! time limit, a thousand concurrent requests, the listen backlog), after each of
//! which the server keeps serving: a module of `tests/api.rs`.

use super::*;

/// A huge duration, a tiny dt or a tiny record period is refused before it runs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn work_caps() {
    let a = start(Limits::default()).await;
    for (ov, start) in [
        (
            // The scenario's own row cap (10^6 recorded rows) refuses it first.
            json!({ "simulation.duration": 100000 }),
            "records 10000001 rows over simulation.duration = 100000",
        ),
        (
            json!({ "simulation.dt": 1e-6, "simulation.control_period": 1e-6, "simulation.record_period": 1e-3 }),
            "simulation: 60 s at dt = 0.000001 s is 60000000 steps",
        ),
        (
            json!({ "simulation.duration": 4000, "simulation.record_period": 0.001 }),
            "records 4000001 rows over simulation.duration = 4000",
        ),
    ] {
        let (st, v) = post(a, "/api/run", &json!({ "overrides": ov })).await;
        assert_eq!(st, 400, "{v}");
        assert!(error_of(&v).contains(start), "{}", error_of(&v));
    }
    // Refused, not run: with the time limit at 0 s a request that ran would be 408.
    let strict = start(Limits {
        time_limit: Duration::ZERO,
        ..Limits::default()
    })
    .await;
    let (st, v) = post(
        strict,
        "/api/run",
        &json!({ "overrides": { "simulation.duration": 100000 } }),
    )
    .await;
    assert_eq!(st, 400, "{v}");
    // Every controller of compare's default set multiplies the work.
    let (st, v) = post(
        a,
        "/api/compare",
        &json!({ "overrides": { "simulation.duration": 1000 } }),
    )
    .await;
    assert_eq!(st, 400);
    let n = asgism_sim::controllers::compare_default().len();
    assert!(
        error_of(&v).contains(&format!("× {n} controller(s) = {}000000 steps", n)),
        "{v}"
    );
}

/// A 100 MB body gets 413 with a message, and the server keeps serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn body_cap() {
    let a = start(Limits::default()).await;
    let s = TcpStream::connect(a).await.unwrap();
    let (mut rd, mut wr) = s.into_split();
    let total = 100usize << 20;
    let writer = tokio::spawn(async move {
        let _ = wr
            .write_all(head("POST", "/api/run", total).as_bytes())
            .await;
        let chunk = vec![b' '; 1 << 16];
        let mut sent = 0;
        while sent < total {
            if wr.write_all(&chunk).await.is_err() {
                break;
            }
            sent += chunk.len();
        }
        sent
    });
    let mut resp = Vec::new();
    tokio::time::timeout(Duration::from_secs(60), rd.read_to_end(&mut resp))
        .await
        .expect("an answer")
        .ok();
    let (st, b) = split(&resp);
    assert_eq!(st, 413, "{b}");
    assert!(b.contains("request body: too large for this server"), "{b}");
    writer.abort();
    assert_eq!(
        post(a, "/api/run", &json!({ "trajectories": false }))
            .await
            .0,
        200
    );
}

/// One more simulating request than allowed gets 503; a client that goes away
/// stops its runs and frees its place.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrency_limit() {
    let a = start(Limits {
        max_concurrent: 1,
        ..Limits::default()
    })
    .await;
    let body = long_run().to_string();
    let mut first = TcpStream::connect(a).await.unwrap();
    first
        .write_all(format!("{}{body}", head("POST", "/api/run/stream", body.len())).as_bytes())
        .await
        .unwrap();
    // The first run holds the one place once it reports progress.
    running(&mut first).await;
    let (st, v) = post(a, "/api/run", &json!({ "trajectories": false })).await;
    assert_eq!(st, 503, "{v}");
    assert!(error_of(&v).starts_with("server busy: 1 requests are simulating"));
    // Pages and lists do not need a place.
    assert_eq!(get(a, "/api/scenarios").await.0, 200);
    drop(first);
    let mut ok = false;
    for _ in 0..100 {
        tokio::time::sleep(Duration::from_millis(50)).await;
        let body = json!({ "trajectories": false, "overrides": { "simulation.duration": 1 } });
        if post(a, "/api/run", &body).await.0 == 200 {
            ok = true;
            break;
        }
    }
    assert!(ok, "the place was freed after the client left");
}

/// Past the time limit: 408 with a message, the runs stop, the server keeps serving.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn time_limit() {
    let a = start(Limits {
        max_concurrent: 1,
        time_limit: Duration::from_millis(200),
        ..Limits::default()
    })
    .await;
    let (st, v) = post(a, "/api/run", &long_run()).await;
    assert_eq!(st, 408, "{v}");
    assert!(error_of(&v).starts_with("time limit: the runs took longer than 0.2 s"));
    let mut ok = false;
    for _ in 0..100 {
        let body = json!({ "trajectories": false, "overrides": { "simulation.duration": 0.5 } });
        if post(a, "/api/run", &body).await.0 == 200 {
            ok = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(ok, "the stopped run freed its place");
}

/// The resident set size of this process (the server runs in it), in KiB.
fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// One request that may fail at the socket: the error's kind then.
async fn try_post(
    addr: SocketAddr,
    path: &str,
    body: &[u8],
) -> Result<(u16, String), std::io::ErrorKind> {
    let mut s = TcpStream::connect(addr).await.map_err(|e| e.kind())?;
    s.write_all(head("POST", path, body.len()).as_bytes())
        .await
        .map_err(|e| e.kind())?;
    s.write_all(body).await.map_err(|e| e.kind())?;
    let mut resp = Vec::new();
    s.read_to_end(&mut resp).await.map_err(|e| e.kind())?;
    if resp.is_empty() {
        return Err(std::io::ErrorKind::UnexpectedEof);
    }
    Ok(split(&resp))
}

/// A thousand clients at once, each asking for a run of the paper scene: every client
/// gets an HTTP answer (no connection is reset: the listen backlog,
/// [`asgism_web::LISTEN_BACKLOG`], holds the burst), every answer is 200 or 503 with the
/// busy message (never another status), the server answers afterwards, and the
/// process's resident memory grows by less than 256 MiB (printed with `--nocapture`;
/// measured in the README). The bound is loose because the other tests of this file
/// run in the same process at the same time; a server that kept every request's body,
/// answer or runs would still exceed it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_thousand_concurrent_requests() {
    let a = start(Limits::default()).await;
    let body = json!({ "trajectories": false, "overrides": { "simulation.duration": 2 } })
        .to_string()
        .into_bytes();
    assert_eq!(try_post(a, "/api/run", &body).await.unwrap().0, 200);
    let before = rss_kib();
    let tasks: Vec<_> = (0..1000)
        .map(|_| {
            let body = body.clone();
            tokio::spawn(async move { try_post(a, "/api/run", &body).await })
        })
        .collect();
    let mut counts = std::collections::BTreeMap::new();
    let mut failed = std::collections::BTreeMap::new();
    for t in tasks {
        match t.await.unwrap() {
            Ok((st, b)) => {
                if st == 503 {
                    assert!(b.contains("server busy: 4 requests are simulating"), "{b}");
                }
                *counts.entry(st).or_insert(0) += 1;
            }
            Err(kind) => *failed.entry(format!("{kind:?}")).or_insert(0) += 1,
        }
    }
    let after = rss_kib();
    eprintln!(
        "1000 clients: {counts:?}, failed at the socket: {failed:?}; RSS {before} KiB \
         before, {after} KiB after"
    );
    assert!(failed.is_empty(), "failed at the socket: {failed:?}");
    assert!(counts.keys().all(|s| *s == 200 || *s == 503), "{counts:?}");
    assert!(counts.get(&200).copied().unwrap_or(0) > 0, "{counts:?}");
    assert!(counts.get(&503).copied().unwrap_or(0) > 0, "{counts:?}");
    assert!(after < before + 256 * 1024, "RSS {before} → {after} KiB");
    assert_eq!(try_post(a, "/api/run", &body).await.unwrap().0, 200);
}

/// A thousand connections that arrive before the server accepts any (it starts 300 ms
/// later) wait in the listen backlog, and each gets an HTTP answer, 200 or 503. (With
/// the backlog of 128 that `tokio::net::TcpListener::bind` gives, the queue overflows,
/// Linux answers with SYN cookies and resets the connections it cannot honour.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_burst_waits_in_the_listen_backlog() {
    let l = asgism_web::bind("127.0.0.1:0".parse().unwrap())
        .await
        .unwrap();
    let a = l.local_addr().unwrap();
    let body = json!({ "trajectories": false, "overrides": { "simulation.duration": 0.1 } })
        .to_string()
        .into_bytes();
    let tasks: Vec<_> = (0..1000)
        .map(|_| {
            let body = body.clone();
            tokio::spawn(async move { try_post(a, "/api/run", &body).await })
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(300)).await;
    tokio::spawn(asgism_web::serve(l, Limits::default()));
    let mut counts = std::collections::BTreeMap::new();
    let mut failed = std::collections::BTreeMap::new();
    for t in tasks {
        match t.await.unwrap() {
            Ok((st, _)) => *counts.entry(st).or_insert(0) += 1,
            Err(kind) => *failed.entry(format!("{kind:?}")).or_insert(0) += 1,
        }
    }
    eprintln!("1000 queued clients: {counts:?}, failed at the socket: {failed:?}");
    assert!(
        failed.is_empty(),
        "failed at the socket: {failed:?}, answered {counts:?}"
    );
    assert!(counts.keys().all(|s| *s == 200 || *s == 503), "{counts:?}");
}

/// Many clients at once: each gets an answer (a reset connection fails its task), 200
/// or 503, never anything else, and the server answers afterwards.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn many_concurrent_requests() {
    let a = start(Limits::default()).await;
    let body = json!({ "trajectories": false, "overrides": { "simulation.duration": 1 } });
    // 300 clients, 75 times the concurrency limit, more than a listen backlog of 128
    // holds.
    let tasks: Vec<_> = (0..300)
        .map(|_| {
            let body = body.clone();
            tokio::spawn(async move { post(a, "/api/run", &body).await.0 })
        })
        .collect();
    let mut counts = std::collections::BTreeMap::new();
    for t in tasks {
        *counts.entry(t.await.unwrap()).or_insert(0) += 1;
    }
    assert!(counts.keys().all(|s| *s == 200 || *s == 503), "{counts:?}");
    assert!(counts.get(&200).copied().unwrap_or(0) > 0, "{counts:?}");
    assert_eq!(post(a, "/api/run", &body).await.0, 200);
}
