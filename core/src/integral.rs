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

/// [`unsigned`] for a query parameter, whose values are text: `5` and `5.0`
/// are both 5, as in a JSON body.
pub fn text_unsigned<'de, D: Deserializer<'de>, T: Unsigned>(d: D) -> Result<T, D::Error> {
    struct TextVisitor<T>(PhantomData<T>);
    impl<T: Unsigned> Visitor<'_> for TextVisitor<T> {
        type Value = T;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "an integer from 0 to {}", T::MAX)
        }

        fn visit_str<E: Error>(self, v: &str) -> Result<T, E> {
            let integral = IntegralVisitor::<T>(PhantomData);
            match (v.parse::<u64>(), v.parse::<f64>()) {
                (Ok(u), _) => integral.visit_u64(u),
                (Err(_), Ok(f)) if f.is_finite() && !v.contains(['x', 'X']) => {
                    integral.visit_f64(f)
                }
                _ => Err(E::invalid_value(Unexpected::Str(v), &self)),
            }
        }
    }
    d.deserialize_str(TextVisitor(PhantomData))
}

/// [`text_unsigned`] for an optional parameter (with `#[serde(default)]`).
pub fn text_unsigned_opt<'de, D: Deserializer<'de>, T: Unsigned>(
    d: D,
) -> Result<Option<T>, D::Error> {
    text_unsigned(d).map(Some)
}

/// A signed integer type a JSON integer can become.
pub trait Signed: TryFrom<i64> + Copy {
    /// The smallest value.
    const MIN: i64;
    /// The largest value.
    const MAX: i64;
}

impl Signed for i8 {
    const MIN: i64 = i8::MIN as i64;
    const MAX: i64 = i8::MAX as i64;
}

impl Signed for i64 {
    const MIN: i64 = i64::MIN;
    const MAX: i64 = i64::MAX;
}

struct SignedVisitor<T>(PhantomData<T>);

impl<T: Signed> Visitor<'_> for SignedVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an integer from {} to {}", T::MIN, T::MAX)
    }

    fn visit_i64<E: Error>(self, v: i64) -> Result<T, E> {
        if !(T::MIN..=T::MAX).contains(&v) {
            return Err(E::invalid_value(Unexpected::Signed(v), &self));
        }
        T::try_from(v).map_err(|_| E::invalid_value(Unexpected::Signed(v), &self))
    }

    fn visit_u64<E: Error>(self, v: u64) -> Result<T, E> {
        let s = i64::try_from(v).map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &self))?;
        self.visit_i64(s)
    }

    fn visit_f64<E: Error>(self, v: f64) -> Result<T, E> {
        // [-2^63, 2^63): every float there with no fraction is exactly an i64.
        let range = -9_223_372_036_854_775_808.0..9_223_372_036_854_775_808.0;
        if v.fract() == 0.0 && range.contains(&v) {
            self.visit_i64(v as i64)
        } else {
            Err(E::invalid_value(Unexpected::Float(v), &self))
        }
    }
}

/// Deserialises a signed integer from any integral JSON number.
pub fn signed<'de, D: Deserializer<'de>, T: Signed>(d: D) -> Result<T, D::Error> {
    d.deserialize_any(SignedVisitor(PhantomData))
}

/// A list of [`signed`] integers (a map's cells).
pub fn signed_list<'de, D: Deserializer<'de>, T: Signed>(d: D) -> Result<Vec<T>, D::Error> {
    struct ListVisitor<T>(PhantomData<T>);
    impl<'de, T: Signed> Visitor<'de> for ListVisitor<T> {
        type Value = Vec<T>;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "a list of integers from {} to {}", T::MIN, T::MAX)
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
            struct One<T>(T);
            impl<'de, T: Signed> serde::Deserialize<'de> for One<T> {
                fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                    signed(d).map(One)
                }
            }
            let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
            while let Some(One(x)) = seq.next_element::<One<T>>()? {
                out.push(x);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(ListVisitor(PhantomData))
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

    #[derive(serde::Deserialize, Debug)]
    struct Cells {
        #[serde(deserialize_with = "super::signed")]
        threshold: i64,
        #[serde(deserialize_with = "super::signed_list")]
        data: Vec<i8>,
    }

    #[test]
    fn signed_integers_and_lists_take_integral_floats() {
        let c: Cells =
            serde_json::from_str(r#"{"threshold": 30.0, "data": [-1, 0.0, 100, -1.0]}"#).unwrap();
        assert_eq!((c.threshold, c.data), (30, vec![-1, 0, 100, -1]));
        for bad in [
            r#"{"threshold": 30.5, "data": []}"#,
            r#"{"threshold": "30", "data": []}"#,
            r#"{"threshold": 1, "data": [128]}"#,
            r#"{"threshold": 1, "data": [0.5]}"#,
            r#"{"threshold": 1, "data": 5}"#,
        ] {
            let e = serde_json::from_str::<Cells>(bad).unwrap_err().to_string();
            assert!(e.contains("integer"), "{bad}: {e}");
        }
    }

    #[derive(serde::Deserialize, Debug, PartialEq)]
    struct Page {
        #[serde(default, deserialize_with = "super::text_unsigned_opt")]
        limit: Option<u32>,
    }

    #[test]
    fn query_text_takes_integral_floats_too() {
        let q = |s: &str| serde_urlencoded::from_str::<Page>(s).map(|p| p.limit);
        assert_eq!(q("limit=5").unwrap(), Some(5));
        assert_eq!(q("limit=5.0").unwrap(), Some(5));
        assert_eq!(q("limit=5e0").unwrap(), Some(5));
        assert_eq!(q("").unwrap(), None);
        for bad in [
            "limit=5.5",
            "limit=-1",
            "limit=4294967296",
            "limit=abc",
            "limit=inf",
        ] {
            let e = q(bad).unwrap_err().to_string();
            assert!(e.contains("an integer from 0 to"), "{bad}: {e}");
        }
    }
}
