//! [`Xyz`]: a point or vector of a scene, written `(x, y)` in a 2D scene and `(x, y, z)` in a
//! 3D one.

use std::fmt;

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A point or vector of the scene (a position in m, a velocity in m/s, an acceleration in
/// m/s², a dimensionless gradient), with the scene's number of components: `(x, y)` in a 2D
/// scene, `(x, y, z)` in a 3D one ([`crate::Scenario::dimensions`]). A file may write either;
/// validation reports a vector whose count does not match the scene's, with its dotted path.
///
/// A 2D vector is written back as `(x, y)`, exactly as a `(f64, f64)` pair was before 3D
/// scenes existed, so 2D files and the `scenario.ron` a run records read and print unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Xyz {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component: `None` when written as `(x, y)`.
    pub z: Option<f64>,
}

impl Xyz {
    /// The 2D vector `(x, y)`.
    pub const fn xy(x: f64, y: f64) -> Self {
        Xyz { x, y, z: None }
    }

    /// The 3D vector `(x, y, z)`.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Xyz { x, y, z: Some(z) }
    }

    /// The number of components written: 2 or 3.
    pub fn components(&self) -> usize {
        if self.z.is_some() { 3 } else { 2 }
    }

    /// The components as an array, z = 0 when written as `(x, y)`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.x, self.y, self.z.unwrap_or(0.0)]
    }

    /// The `(x, y)` pair (z dropped).
    pub fn to_pair(&self) -> (f64, f64) {
        (self.x, self.y)
    }

    /// Component `a` (0 = x, 1 = y, 2 = z; z = 0 when not written).
    pub fn get(&self, a: usize) -> f64 {
        self.to_array()[a]
    }

    /// Whether every written component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_none_or(f64::is_finite)
    }
}

impl Default for Xyz {
    /// `(0, 0)`: a zero vector that takes the scene's dimension (see [`Xyz::components`]: a default
    /// vector is never reported as of the wrong dimension).
    fn default() -> Self {
        Xyz::xy(0.0, 0.0)
    }
}

impl From<(f64, f64)> for Xyz {
    fn from((x, y): (f64, f64)) -> Self {
        Xyz::xy(x, y)
    }
}

impl From<(f64, f64, f64)> for Xyz {
    fn from((x, y, z): (f64, f64, f64)) -> Self {
        Xyz::new(x, y, z)
    }
}

impl fmt::Display for Xyz {
    /// `(x, y)` or `(x, y, z)` with Rust's shortest round-trip numbers.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.z {
            None => write!(f, "({}, {})", self.x, self.y),
            Some(z) => write!(f, "({}, {}, {})", self.x, self.y, z),
        }
    }
}

impl Serialize for Xyz {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut t = serializer.serialize_tuple(self.components())?;
        t.serialize_element(&self.x)?;
        t.serialize_element(&self.y)?;
        if let Some(z) = self.z {
            t.serialize_element(&z)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Xyz {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct XyzVisitor;
        impl<'de> Visitor<'de> for XyzVisitor {
            type Value = Xyz;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a vector (x, y) or (x, y, z)")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Xyz, A::Error> {
                let x = seq.next_element::<f64>()?.ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let y = seq.next_element::<f64>()?.ok_or_else(|| de::Error::invalid_length(1, &self))?;
                let z = seq.next_element::<f64>()?;
                if z.is_some() && seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Xyz { x, y, z })
            }
        }
        deserializer.deserialize_tuple(3, XyzVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Xyz, String> {
        crate::load::ron_options().from_str::<Xyz>(text).map_err(|e| e.code.to_string())
    }

    #[test]
    fn reads_two_or_three_components_and_writes_them_back_as_written() {
        assert_eq!(read("(1.0, -2.5)"), Ok(Xyz::xy(1.0, -2.5)));
        assert_eq!(read("(1, 2, 3)"), Ok(Xyz::new(1.0, 2.0, 3.0)));
        for v in [Xyz::xy(0.1, -9.81), Xyz::new(0.0, 0.0, -9.81)] {
            let text = crate::load::ron_options().to_string(&v).unwrap();
            assert_eq!(read(&text), Ok(v));
        }
        // exactly as (f64, f64) printed, so 2D files and scenario.ron keep their text
        let pair = crate::load::ron_options().to_string(&(0.1, -9.81)).unwrap();
        assert_eq!(crate::load::ron_options().to_string(&Xyz::xy(0.1, -9.81)).unwrap(), pair);
    }

    #[test]
    fn other_counts_are_errors() {
        assert!(read("(1.0)").unwrap_err().contains("(x, y) or (x, y, z)"), "{:?}", read("(1.0)"));
        assert!(read("(1.0, 2.0, 3.0, 4.0)").is_err());
        assert!(read("1.0").is_err());
    }

    #[test]
    fn components_and_finiteness() {
        let v = Xyz::xy(1.0, 2.0);
        assert_eq!((v.components(), v.to_array(), v.get(2)), (2, [1.0, 2.0, 0.0], 0.0));
        assert!(!Xyz::new(0.0, 0.0, f64::NAN).is_finite());
        assert_eq!(Xyz::new(1.0, 2.0, 3.0).to_string(), "(1, 2, 3)");
    }
}
