//! Occupancy maps: metadata as JSON and cells as a blob, under the map's name,
//! immutable once stored.

use super::tx::{retry_conflicts, WriteKind};
use super::{parse_json, Insert, Result, Store, StoreError};
use pathlab_core::occupancy::{MapInfo, OccupancyMap};
use sqlx::Row;

/// A stored map's id and metadata, without its cells.
#[derive(Clone, Debug, PartialEq)]
pub struct MapEntry {
    /// Id (the map's name).
    pub id: String,
    /// Resolution, origin, size, thresholds.
    pub info: MapInfo,
}

impl Store {
    /// Stores a map under its name unless that name is taken by a different map.
    pub async fn insert_map(&self, map: &OccupancyMap) -> Result<Insert> {
        self.room_for_new_data()?;
        let meta = serde_json::to_string(&map.info()).expect("map info serialises");
        let cells: Vec<u8> = map.data.iter().map(|&v| v as u8).collect();
        retry_conflicts(|| self.write(WriteKind::Adds, async |conn| {
            let existing = sqlx::query("SELECT meta_json, cells FROM maps WHERE id = $1")
                .bind(&map.name)
                .fetch_optional(&mut *conn)
                .await?;
            Ok(match existing {
                Some(row) => {
                    let same = row.get::<String, _>("meta_json") == meta
                        && row.get::<Vec<u8>, _>("cells") == cells;
                    if same {
                        Insert::Unchanged
                    } else {
                        Insert::Conflict
                    }
                }
                None => {
                    sqlx::query(&format!(
                        "INSERT INTO maps (id, meta_json, cells, created_at) VALUES ($1, $2, $3, {})",
                        self.now()
                    ))
                    .bind(&map.name)
                    .bind(&meta)
                    .bind(cells.clone())
                    .execute(&mut *conn)
                    .await?;
                    Insert::Created
                }
            })
        }))
        .await
    }

    /// The map stored under `id`.
    pub async fn map(&self, id: &str) -> Result<Option<OccupancyMap>> {
        let Some(row) = sqlx::query("SELECT meta_json, cells FROM maps WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
        else {
            return Ok(None);
        };
        let info: MapInfo = parse_json(row.get("meta_json"), "map info")?;
        let cells: Vec<u8> = row.get("cells");
        if cells.len() != info.width * info.height {
            return Err(StoreError::Corrupt(format!(
                "map {id:?} holds {} cells, not {} x {}",
                cells.len(),
                info.width,
                info.height
            )));
        }
        Ok(Some(OccupancyMap::from_info(
            id.to_string(),
            info,
            cells.into_iter().map(|b| b as i8).collect(),
        )))
    }

    /// Up to `limit` stored maps by id, from just after `after`.
    pub async fn maps(&self, after: &str, limit: u32) -> Result<Vec<MapEntry>> {
        let rows = sqlx::query("SELECT id, meta_json FROM maps WHERE id > $1 ORDER BY id LIMIT $2")
            .bind(after)
            .bind(i64::from(limit))
            .fetch_all(&self.pool)
            .await?;
        rows.iter()
            .map(|r| {
                Ok(MapEntry {
                    id: r.get("id"),
                    info: parse_json(r.get("meta_json"), "map info")?,
                })
            })
            .collect()
    }
}
