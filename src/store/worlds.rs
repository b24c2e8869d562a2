//! Worlds: stored as JSON under their id (= name), immutable once stored.

use super::tx::{retry_conflicts, WriteKind};
use super::{parse_json, Insert, Result, Store};
use pathlab_core::world::World;
use sqlx::Row;

impl Store {
    /// Stores a world under its name (its id) unless that id is taken.
    pub async fn insert_world(&self, world: &World) -> Result<Insert> {
        self.room_for_new_data()?;
        let id = world.name.as_str();
        let json = serde_json::to_string(world).expect("worlds serialise");
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                let existing: Option<String> =
                    sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = $1")
                        .bind(id)
                        .fetch_optional(&mut *conn)
                        .await?;
                Ok(match existing {
                    Some(old) if old == json => Insert::Unchanged,
                    Some(_) => Insert::Conflict,
                    None => {
                        sqlx::query(&format!(
                            "INSERT INTO worlds (id, world_json, created_at) VALUES ($1, $2, {})",
                            self.now()
                        ))
                        .bind(id)
                        .bind(&json)
                        .execute(&mut *conn)
                        .await?;
                        Insert::Created
                    }
                })
            })
        })
        .await
    }

    /// The world stored under `id`.
    pub async fn world(&self, id: &str) -> Result<Option<World>> {
        let json: Option<String> =
            sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = $1")
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
        json.map(|j| parse_json(&j, "world")).transpose()
    }

    /// Up to `limit` stored worlds by id, after `after`.
    pub async fn worlds(&self, after: &str, limit: u32) -> Result<Vec<World>> {
        let rows = sqlx::query("SELECT world_json FROM worlds WHERE id > $1 ORDER BY id LIMIT $2")
            .bind(after)
            .bind(i64::from(limit))
            .fetch_all(&self.pool)
            .await?;
        rows.iter()
            .map(|r| parse_json(r.get("world_json"), "world"))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::rt;
    use super::*;

    #[test]
    fn worlds_are_immutable_under_their_id() {
        rt().block_on(async {
            let s = Store::open("sqlite::memory:").await.unwrap();
            let mut w = pathlab_core::world::builtin("easy").unwrap();
            w.name = "mine".into();
            assert_eq!(s.insert_world(&w).await.unwrap(), Insert::Created);
            assert_eq!(s.insert_world(&w).await.unwrap(), Insert::Unchanged);
            w.goal = [4.0, 4.0];
            assert_eq!(s.insert_world(&w).await.unwrap(), Insert::Conflict);
            assert_eq!(s.world("mine").await.unwrap().unwrap().goal, [4.5, 4.5]);
        });
    }
}
