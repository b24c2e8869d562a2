//! [`ParamError`]: a simulation, planner or experiment parameter that is wrong,
//! by its path and why. What every `validate` of a parameter struct returns, and
//! what the service turns into a 422 (HTTP) or INVALID_ARGUMENT (gRPC).

use std::fmt;

/// A parameter that is wrong: where it is (`sim.max_speed`, `planner.population`,
/// `params.sim.dt`, `seeds[2]`) and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParamError {
    /// A value out of its range, or inconsistent with another: "`field` `reason`"
    /// (`sim.beams must be in 1..=4096 (got 0)`).
    Invalid {
        /// The parameter's path.
        field: String,
        /// What it must be.
        reason: String,
    },
    /// A value of the wrong type, or a field that does not exist: "`field`:
    /// `reason`" (`sim.max_speed: invalid type: string "x", expected f64`), or
    /// the reason alone where the whole document is wrong.
    Malformed {
        /// The parameter's path (empty: the document itself).
        field: String,
        /// serde's account of it.
        reason: String,
    },
}

impl ParamError {
    /// A value out of range: `message` is the field's path, a space, and what it
    /// must be (`"sim.dt must be > 0"`).
    pub fn invalid(message: impl Into<String>) -> ParamError {
        let message = message.into();
        let (field, reason) = message.split_once(' ').unwrap_or((message.as_str(), ""));
        ParamError::Invalid {
            field: field.to_string(),
            reason: reason.to_string(),
        }
    }

    /// The parameter's path.
    pub fn field(&self) -> &str {
        match self {
            ParamError::Invalid { field, .. } | ParamError::Malformed { field, .. } => field,
        }
    }

    /// Why it is wrong.
    pub fn reason(&self) -> &str {
        match self {
            ParamError::Invalid { reason, .. } | ParamError::Malformed { reason, .. } => reason,
        }
    }

    /// The same error one level down, under `root` (`params`): `sim.dt` becomes
    /// `params.sim.dt`.
    pub fn under(self, root: &str) -> ParamError {
        if root.is_empty() {
            return self;
        }
        let join = |field: String| {
            if field.is_empty() {
                root.to_string()
            } else {
                format!("{root}.{field}")
            }
        };
        match self {
            ParamError::Invalid { field, reason } => ParamError::Invalid {
                field: join(field),
                reason,
            },
            ParamError::Malformed { field, reason } => ParamError::Malformed {
                field: join(field),
                reason,
            },
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Invalid { field, reason } => write!(f, "{field} {reason}"),
            ParamError::Malformed { field, reason } if field.is_empty() => f.write_str(reason),
            ParamError::Malformed { field, reason } => write!(f, "{field}: {reason}"),
        }
    }
}

impl std::error::Error for ParamError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_names_the_field_first() {
        let e = ParamError::invalid("sim.dt must be a number > 0 (got 0)");
        assert_eq!(
            (e.field(), e.reason()),
            ("sim.dt", "must be a number > 0 (got 0)")
        );
        assert_eq!(e.to_string(), "sim.dt must be a number > 0 (got 0)");
        let e = e.under("params");
        assert_eq!(e.to_string(), "params.sim.dt must be a number > 0 (got 0)");
        let m = ParamError::Malformed {
            field: String::new(),
            reason: "expected a map".into(),
        };
        assert_eq!(m.clone().to_string(), "expected a map");
        assert_eq!(m.under("params").to_string(), "params: expected a map");
    }
}
