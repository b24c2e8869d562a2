//! The schema migrations of both backends (`migrations/sqlite`,
//! `migrations/postgres`), embedded in the binary. `build.rs` lists each
//! directory's files (`include_str!` of every `NNNN_description.sql`, in the
//! order of their names); they become a `sqlx::migrate::Migrator` here, read
//! as sqlx reads a migrations directory (version from the number, description
//! from the rest with `_` as spaces, a `-- no-transaction` first line runs it
//! outside a transaction), which the tests hold to `Migrator::new` of the same
//! directory. sqlx's `migrate!` macro does the same, at the price of building
//! sqlx's drivers a second time for the compiler (its proc macro links them).

use sqlx::migrate::{Migration, MigrationType, Migrator};
use std::borrow::Cow;

/// `(file name, SQL)` of every migration, per backend, in version order.
mod embedded {
    include!(concat!(env!("OUT_DIR"), "/migrations.rs"));
}

/// The SQLite store's migrations.
pub(crate) fn sqlite() -> Migrator {
    migrator(embedded::SQLITE)
}

/// The PostgreSQL store's migrations.
pub(crate) fn postgres() -> Migrator {
    migrator(embedded::POSTGRES)
}

fn migrator(files: &'static [(&'static str, &'static str)]) -> Migrator {
    let migrations = files
        .iter()
        .map(|&(name, sql)| {
            // build.rs lists only `<digits>_<description>.sql` files.
            let (version, rest) = name.split_once('_').expect("NNNN_description.sql");
            let description = rest.trim_end_matches(".sql").replace('_', " ");
            Migration::new(
                version.parse().expect("a numeric version"),
                Cow::Owned(description),
                MigrationType::Simple,
                Cow::Borrowed(sql),
                sql.starts_with("-- no-transaction"),
            )
        })
        .collect::<Vec<_>>();
    Migrator {
        migrations: Cow::Owned(migrations),
        ..Migrator::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded migrators are sqlx's own reading of the directories:
    /// every file, with the same version, description, type, checksum and
    /// transaction mode, in the same order.
    #[tokio::test]
    async fn the_embedded_migrations_are_sqlxs_reading_of_the_directories() {
        for (dir, embedded) in [("sqlite", sqlite()), ("postgres", postgres())] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("migrations")
                .join(dir);
            let read = Migrator::new(path).await.unwrap();
            assert!(read.migrations.len() >= 4, "{dir}");
            assert_eq!(read.migrations.len(), embedded.migrations.len(), "{dir}");
            for (a, b) in read.migrations.iter().zip(embedded.migrations.iter()) {
                assert_eq!(a.version, b.version, "{dir}");
                assert_eq!(a.description, b.description, "{dir} {}", a.version);
                assert_eq!(a.migration_type, b.migration_type, "{dir} {}", a.version);
                assert_eq!(a.checksum, b.checksum, "{dir} {}", a.version);
                assert_eq!(a.no_tx, b.no_tx, "{dir} {}", a.version);
            }
            assert_eq!(read.ignore_missing, embedded.ignore_missing);
            assert_eq!(read.locking, embedded.locking);
        }
    }
}
