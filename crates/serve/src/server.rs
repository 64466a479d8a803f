//! Starting the service: [`Server::bind`] (loads the model, refuses a non-loopback address
//! unless allowed, binds), [`Server::run`] (serves until a shutdown signal), and
//! [`Server::spawn`] (serves on a background thread: tests, benchmarks).

use std::net::{SocketAddr, TcpListener};
use std::sync::Arc;

use crate::config::ServeConfig;
use crate::error::ServeError;
use crate::state::AppState;

/// A bound, loaded service not yet serving.
#[derive(Debug)]
pub struct Server {
    state: Arc<AppState>,
    listener: TcpListener,
    addr: SocketAddr,
}

/// A service serving on a background thread; dropping it stops the service.
#[derive(Debug)]
pub struct ServerHandle {
    /// The bound address.
    pub addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<Result<(), ServeError>>>,
}

impl ServerHandle {
    /// `http://ADDR`.
    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// Stops the service and waits for it.
    pub fn stop(mut self) -> Result<(), ServeError> {
        self.stop_inner()
    }

    fn stop_inner(&mut self) -> Result<(), ServeError> {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        match self.thread.take() {
            Some(t) => t.join().unwrap_or_else(|_| {
                panic!(
                    "the server thread panicked (a bug: handlers are behind a catch-panic layer)"
                )
            }),
            None => Ok(()),
        }
    }
}

impl Drop for ServerHandle {
    fn drop(&mut self) {
        let _ = self.stop_inner();
    }
}

/// Whether `addr` may be served with `allow_remote`.
pub fn check_address(addr: SocketAddr, allow_remote: bool) -> Result<(), ServeError> {
    if addr.ip().is_loopback() || allow_remote {
        Ok(())
    } else {
        Err(ServeError::NotLoopback(addr))
    }
}

impl Server {
    /// Checks the address, loads everything, binds.
    pub fn bind(config: ServeConfig) -> Result<Server, ServeError> {
        check_address(config.addr, config.allow_remote)?;
        let addr = config.addr;
        let state = Arc::new(AppState::load(config)?);
        let listener = TcpListener::bind(addr).map_err(|source| ServeError::Io {
            what: "binding",
            addr,
            source,
        })?;
        let addr = listener.local_addr().map_err(|source| ServeError::Io {
            what: "reading the address of",
            addr,
            source,
        })?;
        listener
            .set_nonblocking(true)
            .map_err(|source| ServeError::Io {
                what: "configuring",
                addr,
                source,
            })?;
        Ok(Server {
            state,
            listener,
            addr,
        })
    }

    /// The bound address (the real port when the config asked for port 0).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The shared state.
    pub fn state(&self) -> &Arc<AppState> {
        &self.state
    }

    /// Serves until `shutdown` completes (inside a tokio runtime).
    pub async fn run(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> Result<(), ServeError> {
        let addr = self.addr;
        let listener =
            tokio::net::TcpListener::from_std(self.listener).map_err(|source| ServeError::Io {
                what: "listening on",
                addr,
                source,
            })?;
        axum::serve(listener, crate::routes::router(self.state))
            .with_graceful_shutdown(shutdown)
            .await
            .map_err(|source| ServeError::Io {
                what: "serving",
                addr,
                source,
            })
    }

    /// Serves on this thread until Ctrl-C (or SIGTERM), then finishes the requests in flight.
    pub fn run_until_ctrl_c(self, worker_threads: usize) -> Result<(), ServeError> {
        let addr = self.addr;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(worker_threads.max(1))
            .enable_all()
            .build()
            .map_err(|source| ServeError::Io {
                what: "starting the runtime for",
                addr,
                source,
            })?;
        runtime.block_on(self.run(async {
            let ctrl_c = async {
                let _ = tokio::signal::ctrl_c().await;
            };
            #[cfg(unix)]
            {
                let term = async {
                    match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
                    {
                        Ok(mut s) => {
                            s.recv().await;
                        }
                        Err(_) => std::future::pending::<()>().await,
                    }
                };
                tokio::select! { _ = ctrl_c => {}, _ = term => {} }
            }
            #[cfg(not(unix))]
            ctrl_c.await;
        }))
    }

    /// Serves on a new thread with its own multi-threaded runtime (`worker_threads` async
    /// workers; inference runs on its blocking pool).
    pub fn spawn(self, worker_threads: usize) -> Result<ServerHandle, ServeError> {
        let addr = self.addr;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(worker_threads.max(1))
            .enable_all()
            .build()
            .map_err(|source| ServeError::Io {
                what: "starting the runtime for",
                addr,
                source,
            })?;
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let thread = std::thread::Builder::new()
            .name(format!("odg-serve {addr}"))
            .spawn(move || {
                runtime.block_on(self.run(async {
                    let _ = rx.await;
                }))
            })
            .map_err(|source| ServeError::Io {
                what: "starting the thread for",
                addr,
                source,
            })?;
        Ok(ServerHandle {
            addr,
            stop: Some(tx),
            thread: Some(thread),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_loopback_address_is_refused_unless_allowed() {
        let lan: SocketAddr = "192.168.1.5:8080".parse().expect("addr");
        let e = check_address(lan, false).unwrap_err().to_string();
        assert!(
            e.contains("192.168.1.5:8080") && e.contains("--allow-remote"),
            "{e}"
        );
        assert!(check_address(lan, true).is_ok());
        assert!(check_address("127.0.0.1:0".parse().expect("addr"), false).is_ok());
        assert!(check_address("[::1]:0".parse().expect("addr"), false).is_ok());
        assert!(check_address("0.0.0.0:8080".parse().expect("addr"), false).is_err());
    }
}
