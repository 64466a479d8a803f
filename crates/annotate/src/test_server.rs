//! A scripted local chat-completions server for tests (std `TcpListener` on
//! `127.0.0.1:0`, one thread per connection). Each request takes the next [`Reply`] from
//! the script (the last one repeats); the request bodies are kept for inspection.

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What the server does with one request.
#[derive(Clone, Debug)]
pub enum Reply {
    /// HTTP 200 with a chat-completions body whose message content is this text.
    Content(String),
    /// HTTP 200 with this raw body.
    RawBody(String),
    /// This HTTP status with a short body.
    Status(u16),
    /// Read the request, then wait this long before closing without answering.
    Hang(Duration),
}

/// The running server.
#[derive(Debug)]
pub struct ScriptedServer {
    /// `http://127.0.0.1:<port>/v1`.
    pub base_url: String,
    script: Arc<Mutex<VecDeque<Reply>>>,
    bodies: Arc<Mutex<Vec<String>>>,
    in_flight: Arc<AtomicUsize>,
    peak_in_flight: Arc<AtomicUsize>,
}

type Wrap = Arc<dyn Fn(TcpStream) -> std::io::Result<Box<dyn ReadWrite>> + Send + Sync>;

/// A connection the server reads a request from and writes the answer to.
pub trait ReadWrite: Read + Write + Send {}
impl<T: Read + Write + Send> ReadWrite for T {}

impl ScriptedServer {
    /// Starts a plain-HTTP server answering by `script`.
    pub fn start(script: Vec<Reply>) -> std::io::Result<ScriptedServer> {
        Self::start_with(script, "http", Arc::new(|s| Ok(Box::new(s))))
    }

    /// Starts an HTTPS server answering by `script`, with the certificate chain and private
    /// key of the PEM files (`base_url` is `https://localhost:<port>/v1`, so the certificate
    /// must name `localhost`).
    #[cfg(feature = "tls")]
    // ring, as the client (see `vlm::tls::client_config`).
    #[allow(deprecated)]
    pub fn start_tls(
        script: Vec<Reply>,
        cert_chain_pem: &std::path::Path,
        key_pem: &std::path::Path,
    ) -> std::io::Result<ScriptedServer> {
        use rustls::pki_types::pem::PemObject;
        use rustls::pki_types::{CertificateDer, PrivateKeyDer};
        let io = |e: &dyn std::fmt::Display| std::io::Error::other(e.to_string());
        let chain: Vec<CertificateDer<'static>> = CertificateDer::pem_file_iter(cert_chain_pem)
            .map_err(|e| io(&e))?
            .collect::<Result<_, _>>()
            .map_err(|e| io(&e))?;
        let key = PrivateKeyDer::from_pem_file(key_pem).map_err(|e| io(&e))?;
        let config = Arc::new(
            rustls::ServerConfig::builder_with_provider(Arc::new(
                rustls::crypto::ring::default_provider(),
            ))
            .with_safe_default_protocol_versions()
            .map_err(|e| io(&e))?
            .with_no_client_auth()
            .with_single_cert(chain, key)
            .map_err(|e| io(&e))?,
        );
        Self::start_with(
            script,
            "https",
            Arc::new(move |tcp| {
                let conn = rustls::ServerConnection::new(config.clone()).map_err(|e| io(&e))?;
                Ok(Box::new(rustls::StreamOwned::new(conn, tcp)))
            }),
        )
    }

    fn start_with(script: Vec<Reply>, scheme: &str, wrap: Wrap) -> std::io::Result<ScriptedServer> {
        let listener = TcpListener::bind("127.0.0.1:0")?;
        let port = listener.local_addr()?.port();
        let base_url = if scheme == "https" {
            format!("https://localhost:{port}/v1")
        } else {
            format!("http://127.0.0.1:{port}/v1")
        };
        let script = Arc::new(Mutex::new(VecDeque::from(script)));
        let bodies = Arc::new(Mutex::new(Vec::new()));
        let in_flight = Arc::new(AtomicUsize::new(0));
        let peak_in_flight = Arc::new(AtomicUsize::new(0));
        let (s, b, f, p) = (
            script.clone(),
            bodies.clone(),
            in_flight.clone(),
            peak_in_flight.clone(),
        );
        std::thread::spawn(move || {
            for stream in listener.incoming().flatten() {
                let (s, b, f, p) = (s.clone(), b.clone(), f.clone(), p.clone());
                let wrap = wrap.clone();
                std::thread::spawn(move || {
                    let Ok(stream) = wrap(stream) else {
                        return;
                    };
                    let now = f.fetch_add(1, Ordering::SeqCst) + 1;
                    p.fetch_max(now, Ordering::SeqCst);
                    // A request stops being in flight just before its answer is written:
                    // counting until after the write would overlap with the client's next
                    // request, which may start as soon as it has read this answer.
                    let done = std::sync::Once::new();
                    let finish = || {
                        done.call_once(|| {
                            f.fetch_sub(1, Ordering::SeqCst);
                        })
                    };
                    let _ = serve(stream, &s, &b, &finish);
                    finish();
                });
            }
        });
        Ok(ScriptedServer {
            base_url,
            script,
            bodies,
            in_flight,
            peak_in_flight,
        })
    }

    /// Appends replies to the script.
    pub fn push(&self, replies: impl IntoIterator<Item = Reply>) {
        self.script.lock().expect("script lock").extend(replies);
    }

    /// Request bodies received so far.
    pub fn bodies(&self) -> Vec<String> {
        self.bodies.lock().expect("bodies lock").clone()
    }

    /// Requests received so far.
    pub fn requests(&self) -> usize {
        self.bodies.lock().expect("bodies lock").len()
    }

    /// Most requests that were open at once.
    pub fn peak_in_flight(&self) -> usize {
        self.peak_in_flight.load(Ordering::SeqCst)
    }

    /// Requests open now.
    pub fn in_flight(&self) -> usize {
        self.in_flight.load(Ordering::SeqCst)
    }
}

fn serve(
    stream: Box<dyn ReadWrite>,
    script: &Mutex<VecDeque<Reply>>,
    bodies: &Mutex<Vec<String>>,
    finish: &dyn Fn(),
) -> std::io::Result<()> {
    let mut reader = BufReader::new(stream);
    let mut content_length = 0usize;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line)? == 0 {
            return Ok(());
        }
        let l = line.trim_end();
        if l.is_empty() {
            break;
        }
        if let Some((k, v)) = l.split_once(':')
            && k.eq_ignore_ascii_case("content-length")
        {
            content_length = v.trim().parse().unwrap_or(0);
        }
    }
    let mut body = vec![0u8; content_length];
    reader.read_exact(&mut body)?;
    let reply = {
        let mut s = script.lock().expect("script lock");
        if s.len() > 1 {
            s.pop_front()
        } else {
            s.front().cloned()
        }
    };
    bodies
        .lock()
        .expect("bodies lock")
        .push(String::from_utf8_lossy(&body).into_owned());
    let stream = reader.get_mut();
    let respond = |stream: &mut Box<dyn ReadWrite>, code: u16, body: &str| {
        finish();
        let head = format!(
            "HTTP/1.1 {code} X\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            body.len()
        );
        stream.write_all(head.as_bytes())?;
        stream.write_all(body.as_bytes())?;
        stream.flush()
    };
    match reply {
        Some(Reply::Content(c)) => {
            let body = serde_json::json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": c}}]}).to_string();
            respond(stream, 200, &body)
        }
        Some(Reply::RawBody(b)) => respond(stream, 200, &b),
        Some(Reply::Status(code)) => respond(stream, code, "{\"error\": \"scripted failure\"}"),
        Some(Reply::Hang(d)) => {
            std::thread::sleep(d);
            Ok(())
        }
        None => respond(stream, 500, "{\"error\": \"empty script\"}"),
    }
}
