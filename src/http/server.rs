//! Serving: bind, run until the shutdown future resolves, then stop
//! accepting, let in-flight requests finish within the grace period, and
//! drain the worker pool.

use std::future::Future;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::serve::ListenerExt;
use tokio::net::TcpListener;

use super::{app, AppState};

/// Serves `state` on `listener` until `shutdown` resolves.
///
/// # Errors
/// I/O errors from the listener.
pub async fn run(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let grace = Duration::from_millis(state.config.shutdown_grace_ms);
    let (started_tx, started_rx) = tokio::sync::oneshot::channel::<()>();
    let flag = state.shutting_down.clone();
    let signal = async move {
        shutdown.await;
        flag.store(true, Ordering::Relaxed);
        tracing::info!("shutdown requested: finishing in-flight requests");
        let _ = started_tx.send(());
    };
    // No Nagle delay: a stream's `ack` and the `plan` right after it are two
    // small writes, and Nagle would hold the second until the client's
    // delayed ACK of the first (tens of ms of re-plan latency).
    let listener = listener.tap_io(|tcp| {
        if let Err(e) = tcp.set_nodelay(true) {
            tracing::debug!(error = %e, "could not set TCP_NODELAY");
        }
    });
    let server = axum::serve(listener, app(state.clone())).with_graceful_shutdown(signal);
    let deadline = async move {
        if started_rx.await.is_ok() {
            tokio::time::sleep(grace).await;
        } else {
            std::future::pending::<()>().await;
        }
    };
    tokio::select! {
        result = server => result?,
        () = deadline => {
            tracing::warn!(grace_ms = grace.as_millis() as u64, "grace period over; exiting with requests still open");
            // Do not wait for the open requests' plans (running or queued,
            // each up to `max_time_ms`): that could outlast the grace period
            // many times over. Their handlers are dropped with the runtime,
            // which raises their cancel flags.
            state.pool.close();
            tracing::info!("stopped");
            return Ok(());
        }
    }
    let pool = state.pool.clone();
    let _ = tokio::task::spawn_blocking(move || pool.shutdown()).await;
    tracing::info!("stopped");
    Ok(())
}

/// The multi-threaded async runtime of the `serve` and `sim` commands; on
/// failure the error is printed and the command's exit code (2) returned.
///
/// # Errors
/// The exit code to return.
pub fn runtime() -> Result<tokio::runtime::Runtime, std::process::ExitCode> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| {
            eprintln!("error: cannot start the async runtime: {e}");
            std::process::ExitCode::from(2)
        })
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = term => {},
    }
}
