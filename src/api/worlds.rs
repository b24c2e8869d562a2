//! Worlds: built-in ones, stored ones, SDF import. A world's id is its name (it
//! seeds runs), and a stored world never changes under its id.

use super::{ApiError, ErrorKind, Service, WorldEntry, WorldPage, WorldRef};
use crate::store::Insert;
use pathlab_core::burger::FOOTPRINT_RADIUS;
use pathlab_core::import::sdf;
use pathlab_core::world::{self, World};

impl Service {
    /// Validates and stores a world under its name; returns whether it was new.
    pub async fn create_world(&self, world: World) -> Result<(bool, WorldEntry), ApiError> {
        self.accepting()?;
        check_world(&world)?;
        let id = world.name.clone();
        if let Some(builtin) = world::builtin(&id) {
            return if builtin == world {
                Ok((false, entry(id, world, true)))
            } else {
                Err(ApiError::new(
                    ErrorKind::Conflict,
                    format!("{id:?} is a built-in world's name; give the world another name"),
                ))
            };
        }
        match self.store.insert_world(&world).await? {
            Insert::Created => Ok((true, entry(id, world, false))),
            Insert::Unchanged => Ok((false, entry(id, world, false))),
            Insert::Conflict => Err(ApiError::new(
                ErrorKind::Conflict,
                format!(
                    "a different world named {id:?} is already stored; worlds are immutable, \
                     give this one another name"
                ),
            )),
        }
    }

    /// Parses a Gazebo SDF world.
    pub fn import_sdf(&self, text: &str, o: &sdf::SdfOptions) -> Result<World, ApiError> {
        if o.preset == Some(sdf::Preset::Barn) && o.name.is_none() {
            return Err(ApiError::invalid(
                "name is required with preset barn: every BARN world is named \"default\"",
            ));
        }
        sdf::import_sdf(text, o).map_err(|e| ApiError::invalid(format!("SDF world: {e}")))
    }

    /// Parses a Gazebo SDF world, with BARN's reference path from a
    /// `path_N.npy` file's bytes (its lattice cells, from start to goal) when
    /// one is given: what BARN's score takes t_opt from.
    pub fn import_sdf_with_reference(
        &self,
        text: &str,
        o: &sdf::SdfOptions,
        reference_npy: Option<&[u8]>,
    ) -> Result<World, ApiError> {
        let mut world = self.import_sdf(text, o)?;
        if let Some(npy) = reference_npy {
            let cells = pathlab_core::barn::read_npy_pairs(npy)
                .map_err(|e| ApiError::invalid(format!("reference_npy: {e}")))?;
            world.reference_path =
                pathlab_core::barn::reference_path(&cells, world.start, world.goal);
        }
        Ok(world)
    }

    /// A world by id.
    pub async fn world(&self, id: &str) -> Result<WorldEntry, ApiError> {
        if let Some(w) = world::builtin(id) {
            return Ok(entry(id.to_string(), w, true));
        }
        match self.store.world(id).await? {
            Some(w) => Ok(entry(id.to_string(), w, false)),
            None => Err(ApiError::not_found(format!("no world with id {id:?}"))),
        }
    }

    /// One page of worlds: the built-in ones first (in their fixed order), then
    /// stored ones by id, after `cursor` (a previous page's `next`).
    pub async fn worlds(
        &self,
        limit: Option<u32>,
        cursor: Option<&str>,
    ) -> Result<WorldPage, ApiError> {
        let limit = super::experiments::page_limit(limit)? as usize;
        if let Some(c) = cursor.filter(|c| !super::types::is_world_id(c)) {
            return Err(ApiError::bad_request(format!(
                "cursor {c:?} is not a world id; give a previous page's next"
            )));
        }
        let builtins: Vec<&str> = world::builtin_names().collect();
        // Where the page starts: after a built-in, or among the stored ones.
        let (skip_builtins, stored_after) = match cursor {
            None => (0, ""),
            Some(c) => match builtins.iter().position(|b| *b == c) {
                Some(i) => (i + 1, ""),
                None => (builtins.len(), c),
            },
        };
        let mut out: Vec<WorldEntry> = builtins[skip_builtins..]
            .iter()
            .take(limit + 1)
            .map(|n| entry(n.to_string(), world::builtin(n).expect("built in"), true))
            .collect();
        if out.len() <= limit {
            let wanted = (limit + 1 - out.len()) as u32;
            for w in self.store.worlds(stored_after, wanted).await? {
                out.push(entry(w.name.clone(), w, false));
            }
        }
        let next = if out.len() > limit {
            out.truncate(limit);
            out.last().map(|w| w.id.clone())
        } else {
            None
        };
        Ok(WorldPage { worlds: out, next })
    }

    /// The world a request names or carries, validated.
    pub(super) async fn resolve(&self, r: WorldRef) -> Result<World, ApiError> {
        match r {
            WorldRef::Id(id) => Ok(self.world(&id).await?.world),
            WorldRef::Inline(w) => {
                check_world(&w)?;
                Ok(*w)
            }
        }
    }
}

fn entry(id: String, world: World, builtin: bool) -> WorldEntry {
    WorldEntry { id, world, builtin }
}

/// World names are ids: in URLs, file names and run identities.
pub(super) fn check_world(world: &World) -> Result<(), ApiError> {
    let name = &world.name;
    if !super::types::is_world_id(name) {
        return Err(ApiError::invalid(format!(
            "name {name:?} must be 1 to 64 letters, digits, '.', '_' or '-', starting with a \
             letter or digit (it is the world's id)"
        )));
    }
    world
        .validate(FOOTPRINT_RADIUS)
        .map_err(|e| ApiError::invalid(format!("world: {e}")))?;
    pathlab_core::sim::SimConfig::default()
        .check_map_size(&world.bounds)
        .map_err(|e| ApiError::invalid(format!("world: {e}")))
}
