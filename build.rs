//! Compiles `proto/pathlab/v1/pathlab.proto` with protox (no system `protoc`), writes
//! the encoded descriptor set for server reflection, and generates the tonic code;
//! lists the store's migrations for `src/store/migrations.rs` to embed.

use prost::Message;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let proto = "proto/pathlab/v1/pathlab.proto";
    println!("cargo:rerun-if-changed={proto}");
    let out = PathBuf::from(std::env::var("OUT_DIR")?);
    migrations(&out)?;
    let fds = protox::compile([proto], ["proto"])?;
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

/// `migrations.rs` in `out`: for each backend's directory, a list of every
/// `NNNN_description.sql` file's name and `include_str!` of it, by name.
fn migrations(out: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?).join("migrations");
    let mut code = String::new();
    for (name, dir) in [("SQLITE", "sqlite"), ("POSTGRES", "postgres")] {
        let dir = root.join(dir);
        println!("cargo:rerun-if-changed={}", dir.display());
        let mut files = Vec::new();
        for entry in std::fs::read_dir(&dir)? {
            let path = entry?.path();
            let file = path
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let (version, rest) = file.split_once('_').unwrap_or(("", ""));
            if !path.is_file() || !rest.ends_with(".sql") {
                continue;
            }
            if version.parse::<i64>().is_err()
                || rest.ends_with(".up.sql")
                || rest.ends_with(".down.sql")
            {
                return Err(
                    format!("{}: a migration is NNNN_description.sql", path.display()).into(),
                );
            }
            files.push((file, path));
        }
        files.sort();
        code.push_str(&format!("pub(super) const {name}: &[(&str, &str)] = &[\n"));
        for (file, path) in files {
            code.push_str(&format!(
                "    ({file:?}, include_str!({:?})),\n",
                path.display().to_string()
            ));
        }
        code.push_str("];\n");
    }
    std::fs::write(out.join("migrations.rs"), code)?;
    Ok(())
}
