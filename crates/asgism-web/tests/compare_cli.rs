//! `POST /api/compare` of the paper scene gives `asgism compare`'s rows: every
//! controller's summary is that of `asgism_sim::run` on the scenario `asgism compare`
//! builds (footprint 0.2 m), computed here before the server starts, with no plan kept
//! (the plan cache is global to the process, hence this file of its own). A second
//! request (its `plan-track` and `asg-ism-safe` plans now kept by the server) and one
//! with the start turned (same grid, the kept plans reused) give the rows of uncached
//! runs. (Moving the paper start moves the grid, which covers it: a new plan.)

use std::net::SocketAddr;

use asgism_sim::controllers;
use asgism_sim::scenario::{self, Scenario, PAPER_TOML};
use asgism_web::Limits;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

async fn post(addr: SocketAddr, path: &str, body: &Value) -> (u16, Value) {
    let body = body.to_string();
    let mut s = TcpStream::connect(addr).await.unwrap();
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).await.unwrap();
    s.write_all(body.as_bytes()).await.unwrap();
    let mut resp = Vec::new();
    s.read_to_end(&mut resp).await.unwrap();
    let text = String::from_utf8(resp).unwrap();
    let status = text.split(' ').nth(1).unwrap().parse().unwrap();
    let (_, b) = text.split_once("\r\n\r\n").unwrap();
    (status, serde_json::from_str(b).unwrap())
}

/// `asgism compare`'s rows: one uncached run per controller, as `summary.json`.
fn cli_rows(sets: &[(String, String)]) -> Vec<Value> {
    let mut sc: Scenario = scenario::from_str(PAPER_TOML, "paper", sets).unwrap();
    sc.file.simulation.footprint_radius = asgism_web::DEFAULT_FOOTPRINT;
    sc.scene.footprint_radius = asgism_web::DEFAULT_FOOTPRINT;
    controllers::compare_default()
        .iter()
        .map(|n| {
            let r = asgism_sim::run(
                &sc.with_controller(n).unwrap(),
                asgism_sim::RunOptions::default(),
            );
            let mut v = serde_json::to_value(&r.summary).unwrap();
            v.as_object_mut().unwrap().remove("mean_update_ns");
            v
        })
        .collect()
}

fn rows(v: &Value) -> Vec<Value> {
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut s = r["summary"].clone();
            s.as_object_mut().unwrap().remove("mean_update_ns");
            s
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_gives_the_cli_rows_cached_or_not() {
    let moved = vec![("start.heading".to_string(), "0.6".to_string())];
    let want = cli_rows(&[]);
    let want_moved = cli_rows(&moved);
    assert_ne!(want, want_moved, "the turned start changes the runs");
    // Through the JSON text once, as the server's answer is read (serde_json's parser
    // is deterministic, so equal numbers read back equal; its writer gives distinct
    // texts to distinct numbers).
    let want: Vec<Value> = want
        .iter()
        .map(|v| serde_json::from_str(&v.to_string()).unwrap())
        .collect();
    let want_moved: Vec<Value> = want_moved
        .iter()
        .map(|v| serde_json::from_str(&v.to_string()).unwrap())
        .collect();
    let l = asgism_web::bind("127.0.0.1:0".parse().unwrap())
        .await
        .unwrap();
    let a = l.local_addr().unwrap();
    tokio::spawn(asgism_web::serve(l, Limits::default()));
    let names = controllers::compare_default();
    for round in ["first", "second (plans kept)"] {
        let (st, v) = post(a, "/api/compare", &json!({ "trajectories": false })).await;
        assert_eq!(st, 200, "{v}");
        assert_eq!(v["controllers"], json!(names));
        for ((got, want), n) in rows(&v).iter().zip(&want).zip(&names) {
            assert_eq!(got, want, "{round} request, {n}");
        }
    }
    let body = json!({ "trajectories": false, "overrides": { "start.heading": 0.6 } });
    let (st, v) = post(a, "/api/compare", &body).await;
    assert_eq!(st, 200, "{v}");
    for ((got, want), n) in rows(&v).iter().zip(&want_moved).zip(&names) {
        assert_eq!(got, want, "start turned, {n}");
    }
}
