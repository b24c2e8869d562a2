//! What the BARN benches share: world_297, the densest of the 50 BARN worlds
//! in `../shared/data/barn/`, or `None` (said) when the data is absent.

use pathlab_core::import::sdf::{import_sdf, Preset, SdfOptions};
use pathlab_core::world::World;

pub fn barn_world() -> Option<World> {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data/barn/worlds/world_297.world");
    let Ok(text) = std::fs::read_to_string(&file) else {
        eprintln!("{} is absent: nothing to measure", file.display());
        return None;
    };
    let opts = SdfOptions {
        name: Some("world_297".into()),
        preset: Some(Preset::Barn),
        ..SdfOptions::default()
    };
    Some(import_sdf(&text, &opts).expect("world_297 imports"))
}
