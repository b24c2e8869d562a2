//! `pathlab health`: whether a running server is ready (the container's check).

use super::CliError;

/// Asks a running server whether it is ready (GET /readyz); exits 0 if so.
/// The container's health check.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// The server's HTTP address.
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    url: String,
    /// Seconds to wait for each step of the request.
    #[arg(long, default_value_t = 3.0)]
    timeout: f64,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let timeout = a.timeout;
    if !(timeout > 0.0 && timeout <= 3600.0) {
        return Err(CliError::Usage(format!(
            "--timeout must be a number of seconds in (0, 3600] (got {timeout})"
        )));
    }
    crate::health::check(&a.url, std::time::Duration::from_secs_f64(timeout))?;
    println!("ready");
    Ok(())
}
