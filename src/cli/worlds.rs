//! `pathlab worlds`: the built-in worlds, one line each.

use super::CliError;
use pathlab_core::world;

pub(super) fn exec() -> Result<(), CliError> {
    for name in world::builtin_names() {
        let w = world::builtin(name).expect("listed names exist");
        println!(
            "{name}\t{} obstacles\t{} walls\tstart {:?}\tgoal {:?}",
            w.obstacles.len(),
            w.walls.len(),
            w.start,
            w.goal
        );
    }
    Ok(())
}
