//! The name a unit enum variant has in JSON, taken from its serde attributes, so
//! that a `name()` method never restates a `rename_all`.

/// `value`'s name as serde serialises it (`Outcome::NoPath` → `"no_path"`).
/// Only for fieldless enum variants, which every caller is.
pub fn serde_name<T: serde::Serialize>(value: &T) -> &'static str {
    serde_variant::to_variant_name(value).expect("a unit enum variant")
}

#[cfg(test)]
mod tests {
    #[test]
    fn names_follow_the_serde_attributes() {
        use crate::run::Outcome;
        assert_eq!(super::serde_name(&Outcome::NoPath), "no_path");
        for o in Outcome::FAILURES {
            assert_eq!(
                serde_json::to_value(o).unwrap(),
                serde_json::Value::from(o.name())
            );
        }
    }
}
