//! The rules values must keep, and the error a constructor returns when one is broken.
//!
//! Every type with rules (a [`Disk`](crate::scene::disk::Disk), the
//! [`Settings`](crate::render::Settings), a [`Camera`](crate::camera::Camera), …) checks them
//! in its constructor and returns an [`Invalid`] naming the broken rule's field relative to
//! what it was given (`outer`, `shading.rings`). A RON file's loader only maps the file's
//! values onto those constructors and puts the error's field under the file's path
//! ([`Invalid::under`]: `scene.disk.outer`), so each rule is written once, wherever its
//! values come from: the file, an animated frame, or a program calling the library.

use glam::{DVec3, Vec3};

/// A value that breaks a rule: where it is, relative to the value being built (empty for
/// the value as a whole), and the rule with the offending value.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {rule}")]
pub struct Invalid {
    /// The field, such as `inner` or `shading.rings`; empty for the value itself.
    pub field: String,
    /// The rule and the offending value, such as `must be between 0 and 1, got 2`.
    pub rule: String,
}

/// The result of a constructor with rules.
pub type Checked<T> = Result<T, Invalid>;

impl Invalid {
    /// `field` breaks `rule`.
    pub fn new(field: impl Into<String>, rule: impl std::fmt::Display) -> Invalid {
        Invalid {
            field: field.into(),
            rule: rule.to_string(),
        }
    }

    /// The same error with its field under `prefix`: `outer` under `scene.disk` is
    /// `scene.disk.outer`; an error of the value itself takes the prefix as its field.
    #[must_use]
    pub fn under(self, prefix: &str) -> Invalid {
        let field = match (prefix.is_empty(), self.field.is_empty()) {
            (true, _) => self.field,
            (false, true) => prefix.to_string(),
            (false, false) => format!("{prefix}.{}", self.field),
        };
        Invalid { field, ..self }
    }
}

/// `ok`, or `rule` broken at `field`.
pub(crate) fn require(ok: bool, field: &str, rule: impl std::fmt::Display) -> Checked<()> {
    if ok {
        Ok(())
    } else {
        Err(Invalid::new(field, rule))
    }
}

/// `x` must be finite and within [low, high]. (These rules are checked for every frame of
/// long sequences: their messages are made only when a value breaks them.)
pub(crate) fn in_range(x: f64, (low, high): (f64, f64), field: &str) -> Checked<()> {
    if x.is_finite() && x >= low && x <= high {
        return Ok(());
    }
    Err(Invalid::new(
        field,
        format!("must be between {low} and {high}, got {x}"),
    ))
}

/// A linear RGB colour: finite and not negative.
pub(crate) fn colour(c: Vec3, field: &str) -> Checked<Vec3> {
    if c.is_finite() && c.min_element() >= 0.0 {
        return Ok(c);
    }
    Err(Invalid::new(
        field,
        format!("must be finite and not negative, got {c}"),
    ))
}

/// A vector of finite numbers.
pub(crate) fn finite_vector(v: DVec3, field: &str) -> Checked<DVec3> {
    if v.is_finite() {
        return Ok(v);
    }
    Err(Invalid::new(
        field,
        format!("must be finite numbers, got {v}"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_go_under_their_prefix() {
        let error = Invalid::new("shading.rings", "must be at least 1, got 0");
        assert_eq!(
            error.clone().under("scene.disk").field,
            "scene.disk.shading.rings"
        );
        assert_eq!(error.clone().under("").field, "shading.rings");
        assert_eq!(Invalid::new("", "x").under("camera").field, "camera");
    }

    #[test]
    fn ranges_refuse_what_lies_outside_and_what_is_not_a_number() {
        assert!(in_range(0.5, (0.0, 1.0), "a").is_ok());
        assert!(in_range(1.0, (0.0, 1.0), "a").is_ok());
        let error = in_range(2.0, (0.0, 1.0), "a").unwrap_err();
        assert_eq!(error.to_string(), "a: must be between 0 and 1, got 2");
        assert!(in_range(f64::NAN, (0.0, 1.0), "a").is_err());
        assert!(colour(Vec3::new(0.0, -1.0, 0.0), "c").is_err());
        assert!(colour(Vec3::splat(f32::INFINITY), "c").is_err());
        assert!(finite_vector(DVec3::new(1.0, f64::NAN, 0.0), "v").is_err());
    }
}
