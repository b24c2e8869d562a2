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
    // Parameters cross the wire in the JSON shape REST takes: the messages carry
    // the Rust structs' own field names, and serde on both makes the conversion.
    let params = "#[derive(serde::Serialize, serde::Deserialize)] #[serde(deny_unknown_fields)]";
    tonic_prost_build::configure()
        .type_attribute(".pathlab.v1.SimParams", params)
        .type_attribute(".pathlab.v1.PlannerParams", params)
        .compile_fds(fds)?;
    Ok(())
}
