//! Compiles `proto/pathlab/v1/pathlab.proto` with protox (no system `protoc`), writes
//! the encoded descriptor set for server reflection, and generates the tonic code.

use prost::Message;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let proto = "proto/pathlab/v1/pathlab.proto";
    println!("cargo:rerun-if-changed={proto}");
    // sqlx::migrate! embeds the migrations; rebuild when they change.
    println!("cargo:rerun-if-changed=migrations");
    let fds = protox::compile([proto], ["proto"])?;
    let out = PathBuf::from(std::env::var("OUT_DIR")?);
    std::fs::write(out.join("pathlab_descriptor.bin"), fds.encode_to_vec())?;
    tonic_prost_build::configure().compile_fds(fds)?;
    Ok(())
}
