//! `pathlab health`: asks a running server's `GET /readyz` and succeeds only when
//! it answers 200 `{"status":"ready"}`. It is the container's health check, so
//! that the image needs no shell tool (curl, wget) for it: one HTTP/1.1 request
//! over a plain TCP socket, with a timeout on every step.

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Why the server is not healthy, or could not be asked.
#[derive(Debug, thiserror::Error)]
pub enum HealthError {
    /// The URL is not `http://host:port[/prefix]`.
    #[error("--url {0:?} must look like http://127.0.0.1:8080")]
    Url(String),
    /// No connection, or the exchange failed.
    #[error("{url}: {source}")]
    Io {
        /// Where.
        url: String,
        /// Why.
        source: std::io::Error,
    },
    /// The server answered, but not ready.
    #[error("{url}/readyz answered {status_line:?}: {body}")]
    NotReady {
        /// Where.
        url: String,
        /// The HTTP status line.
        status_line: String,
        /// The body (an error body names why, e.g. shutting down).
        body: String,
    },
}

/// Checks `{url}/readyz`; `Ok` when the server is ready.
pub fn check(url: &str, timeout: Duration) -> Result<(), HealthError> {
    let bad_url = || HealthError::Url(url.to_string());
    let rest = url.strip_prefix("http://").ok_or_else(bad_url)?;
    let (authority, prefix) = match rest.find('/') {
        Some(i) => (&rest[..i], rest[i..].trim_end_matches('/')),
        None => (rest, ""),
    };
    if authority.is_empty() {
        return Err(bad_url());
    }
    let io = |source| HealthError::Io {
        url: url.to_string(),
        source,
    };
    let addr = authority
        .to_socket_addrs()
        .map_err(io)?
        .next()
        .ok_or_else(bad_url)?;
    let mut stream = TcpStream::connect_timeout(&addr, timeout).map_err(io)?;
    stream.set_read_timeout(Some(timeout)).map_err(io)?;
    stream.set_write_timeout(Some(timeout)).map_err(io)?;
    let request =
        format!("GET {prefix}/readyz HTTP/1.1\r\nHost: {authority}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).map_err(io)?;
    let mut reply = Vec::new();
    // A health answer is a few dozen bytes; never read more than a little.
    stream.take(64 * 1024).read_to_end(&mut reply).map_err(io)?;
    let reply = String::from_utf8_lossy(&reply);
    let (head, body) = reply.split_once("\r\n\r\n").unwrap_or((&reply, ""));
    let status_line = head.lines().next().unwrap_or("").to_string();
    let ok = status_line.split_whitespace().nth(1) == Some("200") && body.contains("\"ready\"");
    if ok {
        Ok(())
    } else {
        Err(HealthError::NotReady {
            url: url.to_string(),
            status_line,
            body: body.trim().chars().take(300).collect(),
        })
    }
}
