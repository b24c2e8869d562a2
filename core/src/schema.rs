//! OpenAPI schemas of the core's types, behind the `schema` feature that only the
//! service turns on: the core's own types derive `utoipa::ToSchema` through
//! `cfg_attr`, and the few whose Rust shape documents too little (`[f64; 2]` is
//! an array of any length) name one of these instead.

/// The OpenAPI schema of a [`Point`](crate::geometry::Point): exactly two numbers, `[x, y]` in metres.
/// (`[f64; 2]` alone documents an array of any length.)
pub struct PointSchema;

impl utoipa::PartialSchema for PointSchema {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, Type};
        ArrayBuilder::new()
            .items(ObjectBuilder::new().schema_type(Type::Number))
            .min_items(Some(2))
            .max_items(Some(2))
            .description(Some("[x, y] (m)"))
            .into()
    }
}

impl utoipa::ToSchema for PointSchema {
    fn name() -> std::borrow::Cow<'static, str> {
        "Point".into()
    }
}

/// The OpenAPI schema of a box's size: exactly two numbers, both > 0.
pub struct SizeSchema;

impl utoipa::PartialSchema for SizeSchema {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, Type};
        ArrayBuilder::new()
            .items(
                ObjectBuilder::new()
                    .schema_type(Type::Number)
                    .exclusive_minimum(Some(0.0)),
            )
            .min_items(Some(2))
            .max_items(Some(2))
            .description(Some("[width, height] (m), both > 0"))
            .into()
    }
}

impl utoipa::ToSchema for SizeSchema {
    fn name() -> std::borrow::Cow<'static, str> {
        "Size".into()
    }
}
