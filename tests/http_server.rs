//! The service over a real socket (127.0.0.1, port 0): concurrency,
//! overload answered at once, panics contained, graceful shutdown (and the
//! error when its grace period ends with requests open).

mod common;

use std::time::{Duration, Instant};

use rrtformer::http::config::Config;
use rrtformer::http::ServeError;
use serde_json::Value;

use common::{
    assert_valid_solution, panicky_executor, plan_body, wait_until, Gate, TestServer, PANIC_MARKER,
    PANIC_SEED,
};

fn client() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

async fn post_plan(client: &reqwest::Client, url: &str, body: &Value) -> reqwest::Response {
    client.post(url).json(body).send().await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn concurrent_clients_all_get_valid_paths() {
    let svc = TestServer::start(
        Config {
            workers: 2,
            queue_capacity: 64,
            ..Config::default()
        },
        None,
    )
    .await;
    let url = svc.url("/v1/plan");
    let tasks: Vec<_> = (0..8u64)
        .map(|t| {
            let url = url.clone();
            tokio::spawn(async move {
                let c = client();
                let mut out = Vec::new();
                for i in 0..2u64 {
                    let seed = 100 + t * 2 + i;
                    let resp = post_plan(&c, &url, &plan_body(seed)).await;
                    let status = resp.status().as_u16();
                    let body: Value = resp.json().await.unwrap();
                    out.push((seed, status, body));
                }
                out
            })
        })
        .collect();
    let mut n = 0;
    for t in tasks {
        for (seed, status, body) in t.await.unwrap() {
            assert_eq!(status, 200, "{body}");
            assert_eq!(body["seed"], seed);
            assert_valid_solution(&body, [2.5, 2.5], [17.5, 2.5]);
            n += 1;
        }
    }
    assert_eq!(n, 16);
    let metrics = client()
        .get(svc.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        metrics.contains("rrtformer_http_requests_total{route=\"/v1/plan\",status=\"200\"} 16"),
        "{metrics}"
    );
    svc.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_full_queue_is_answered_503_at_once() {
    let (gate, exec) = Gate::new();
    let svc = TestServer::start(
        Config {
            workers: 1,
            queue_capacity: 0,
            ..Config::default()
        },
        Some(exec),
    )
    .await;
    let url = svc.url("/v1/plan");
    let busy = tokio::spawn({
        let url = url.clone();
        async move {
            let resp = post_plan(&client(), &url, &plan_body(1)).await;
            (resp.status().as_u16(), resp.json::<Value>().await.unwrap())
        }
    });
    wait_until("the first request to reach the worker", || {
        gate.entered() == 1
    })
    .await;

    let c = client();
    // Warm the connection so the timing below is the service's answer only.
    assert!(c
        .get(svc.url("/healthz"))
        .send()
        .await
        .unwrap()
        .status()
        .is_success());
    let mut fastest = Duration::MAX;
    for seed in 2..5 {
        let started = Instant::now();
        let resp = post_plan(&c, &url, &plan_body(seed)).await;
        let status = resp.status().as_u16();
        let retry_after = resp
            .headers()
            .get("retry-after")
            .map(|v| v.to_str().unwrap().to_string());
        let ctype = resp
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string());
        let body: Value = resp.json().await.unwrap();
        fastest = fastest.min(started.elapsed());
        assert_eq!(status, 503, "{body}");
        assert_eq!(retry_after.as_deref(), Some("1"));
        assert_eq!(ctype.as_deref(), Some("application/problem+json"));
        assert_eq!(body["code"], "OVERLOADED");
    }
    // Structural proof of "at once": all were answered while the first
    // request was still blocked on the gate, and none reached a worker.
    assert!(!busy.is_finished());
    assert_eq!(gate.entered(), 1);
    assert!(
        fastest < Duration::from_millis(50),
        "503 took {fastest:?} (fastest of 3)"
    );

    gate.open();
    let (status, body) = busy.await.unwrap();
    assert_eq!(status, 200, "{body}");
    assert_valid_solution(&body, [2.5, 2.5], [17.5, 2.5]);
    svc.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_panicking_planner_does_not_take_the_service_down() {
    let svc = TestServer::start(
        Config {
            workers: 1,
            queue_capacity: 4,
            ..Config::default()
        },
        Some(panicky_executor()),
    )
    .await;
    let url = svc.url("/v1/plan");
    let c = client();
    for round in 0..2 {
        let resp = post_plan(&c, &url, &plan_body(PANIC_SEED)).await;
        assert_eq!(resp.status().as_u16(), 500, "round {round}");
        let text = resp.text().await.unwrap();
        assert!(!text.contains(PANIC_MARKER), "{text}");
        let body: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(body["code"], "INTERNAL");

        // The single worker survived and serves the next request.
        let resp = post_plan(&c, &url, &plan_body(10 + round)).await;
        assert_eq!(resp.status().as_u16(), 200);
        assert_valid_solution(&resp.json().await.unwrap(), [2.5, 2.5], [17.5, 2.5]);
    }
    assert_eq!(
        c.get(svc.url("/readyz")).send().await.unwrap().status(),
        200
    );
    svc.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn graceful_shutdown_finishes_the_in_flight_request() {
    let (gate, exec) = Gate::new();
    let svc = TestServer::start(
        Config {
            workers: 1,
            queue_capacity: 4,
            shutdown_grace_ms: 20_000,
            ..Config::default()
        },
        Some(exec),
    )
    .await;
    let addr = svc.addr;
    let state = svc.state.clone();
    let url = svc.url("/v1/plan");
    let in_flight = tokio::spawn(async move {
        let resp = post_plan(&client(), &url, &plan_body(21)).await;
        (resp.status().as_u16(), resp.json::<Value>().await.unwrap())
    });
    wait_until("the slow request to reach the worker", || {
        gate.entered() == 1
    })
    .await;

    let stopping = tokio::spawn(svc.stop());
    wait_until("shutdown to begin", || state.shutdown.has_begun()).await;
    // Shutdown waits for the request: neither finishes while it is blocked.
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert!(
        !stopping.is_finished(),
        "serve returned with a request open"
    );
    assert!(!in_flight.is_finished());

    gate.open();
    let (status, body) = tokio::time::timeout(Duration::from_secs(30), in_flight)
        .await
        .expect("the in-flight request completes")
        .unwrap();
    assert_eq!(status, 200, "{body}");
    assert_valid_solution(&body, [2.5, 2.5], [17.5, 2.5]);
    stopping.await.unwrap().expect("serve returns Ok");

    // The listener is closed: new connections are refused.
    let err = tokio::net::TcpStream::connect(addr).await;
    assert!(err.is_err(), "connected after shutdown");
    assert!(!state.pool.is_up(), "the pool was drained");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_when_idle_is_prompt() {
    let svc = TestServer::start(Config::default(), None).await;
    let c = client();
    assert_eq!(
        c.get(svc.url("/healthz")).send().await.unwrap().status(),
        200
    );
    let addr = svc.addr;
    let started = Instant::now();
    svc.stop().await.unwrap();
    // Generous: only the idle keep-alive connection has to close.
    assert!(started.elapsed() < Duration::from_secs(10));
    assert!(tokio::net::TcpStream::connect(addr).await.is_err());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn shutdown_does_not_outlast_the_grace_period() {
    // One worker busy for a minute and two more such plans queued: waiting
    // for them would take ~3 minutes; the grace period is 300 ms.
    let svc = TestServer::start(
        Config {
            workers: 1,
            queue_capacity: 2,
            max_time_ms: 60_000.0,
            shutdown_grace_ms: 300,
            ..Config::default()
        },
        None,
    )
    .await;
    let state = svc.state.clone();
    let url = svc.url("/v1/plan");
    let mut slow = plan_body(1);
    slow["params"] = serde_json::json!({"seed": 1, "max_time_ms": 60_000});
    let _pending: Vec<_> = (0..3)
        .map(|_| {
            let (url, slow) = (url.clone(), slow.clone());
            tokio::spawn(async move { post_plan(&client(), &url, &slow).await.status() })
        })
        .collect();
    let gauges = || {
        let g = state.pool.gauges();
        (
            g.running.load(std::sync::atomic::Ordering::Relaxed),
            g.queued.load(std::sync::atomic::Ordering::Relaxed),
        )
    };
    wait_until("one running and two queued plans", || gauges() == (1, 2)).await;
    let started = Instant::now();
    // Requests were abandoned: `serve` says so (the binary exits non-zero).
    let err = svc.stop().await.expect_err("the grace period expired");
    let took = started.elapsed();
    assert!(
        matches!(
            err,
            ServeError::GraceExpired {
                grace_ms: 300,
                running: 1,
                queued: 2
            }
        ),
        "{err}"
    );
    assert!(
        took >= Duration::from_millis(300),
        "returned before the grace period: {took:?}"
    );
    assert!(took < Duration::from_secs(10), "shutdown took {took:?}");
    assert!(!state.pool.is_up());
}
