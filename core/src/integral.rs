//! Integers as JSON Schema counts them: any JSON number with no fractional part,
//! so `5` and `5.0` are both the integer 5 (serde alone refuses `5.0` for a `u32`).
//! Used with `#[serde(deserialize_with = "...")]` on the integer fields of request
//! bodies; out-of-range and fractional numbers are refused with serde's message.

use serde::de::{Deserializer, Error, Unexpected, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// An unsigned integer type a JSON integer can become.
pub trait Unsigned: TryFrom<u64> + Copy {
    /// The largest value, as a float bound.
    const MAX: u64;
}

impl Unsigned for u32 {
    const MAX: u64 = u32::MAX as u64;
}

impl Unsigned for u64 {
    const MAX: u64 = u64::MAX;
}

impl Unsigned for usize {
    const MAX: u64 = usize::MAX as u64;
}

struct IntegralVisitor<T>(PhantomData<T>);

impl<T: Unsigned> Visitor<'_> for IntegralVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an integer from 0 to {}", T::MAX)
    }

    fn visit_u64<E: Error>(self, v: u64) -> Result<T, E> {
        if v > T::MAX {
            return Err(E::invalid_value(Unexpected::Unsigned(v), &self));
        }
        T::try_from(v).map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &self))
    }

    fn visit_i64<E: Error>(self, v: i64) -> Result<T, E> {
        let u = u64::try_from(v).map_err(|_| E::invalid_value(Unexpected::Signed(v), &self))?;
        self.visit_u64(u)
    }

    fn visit_f64<E: Error>(self, v: f64) -> Result<T, E> {
        // 2^64 is the first float past u64::MAX; every float below it with no
        // fraction is exactly an integer.
        if v.fract() == 0.0 && (0.0..18_446_744_073_709_551_616.0).contains(&v) {
            self.visit_u64(v as u64)
        } else {
            Err(E::invalid_value(Unexpected::Float(v), &self))
        }
    }
}

/// Deserialises an unsigned integer from any integral JSON number.
pub fn unsigned<'de, D: Deserializer<'de>, T: Unsigned>(d: D) -> Result<T, D::Error> {
    d.deserialize_any(IntegralVisitor(PhantomData))
}

/// A list of [`unsigned`] `u64`s for an optional field (with `#[serde(default)]`:
/// absent is `None`; `null` is refused like any other non-list).
pub fn optional_u64_list<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<u64>>, D::Error> {
    #[derive(serde::Deserialize)]
    struct One(#[serde(deserialize_with = "unsigned")] u64);
    let list: Vec<One> = serde::Deserialize::deserialize(d)?;
    Ok(Some(list.into_iter().map(|x| x.0).collect()))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize, Debug)]
    struct Count {
        #[serde(deserialize_with = "super::unsigned")]
        n: u32,
    }

    fn n(json: &str) -> Result<u32, serde_json::Error> {
        serde_json::from_str::<Count>(json).map(|c| c.n)
    }

    #[test]
    fn integral_numbers_of_either_form_are_integers() {
        assert_eq!(n(r#"{"n": 5}"#).unwrap(), 5);
        assert_eq!(n(r#"{"n": 5.0}"#).unwrap(), 5);
        assert_eq!(n(r#"{"n": 4294967295}"#).unwrap(), u32::MAX);
        for bad in [
            r#"{"n": 5.5}"#,
            r#"{"n": -1}"#,
            r#"{"n": 4294967296}"#,
            r#"{"n": "5"}"#,
        ] {
            assert!(n(bad).is_err(), "{bad}");
        }
        assert!(n(r#"{"n": 5.5}"#)
            .unwrap_err()
            .to_string()
            .contains("an integer from 0 to"));
    }
}
