//! Numbers with a checked range, so that a scene value out of range is refused while the file
//! is read, with the key and line of the faulty value in the message.

use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::math::Real;

macro_rules! bounded {
    ($(#[$doc:meta])* $name:ident, $expected:literal, |$v:ident| $ok:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
        pub struct $name(Real);

        impl $name {
            /// What a valid value is, in words (used in error messages).
            pub const EXPECTED: &'static str = $expected;

            /// The value, if it is in range.
            pub fn new($v: Real) -> Option<Self> {
                if $v.is_finite() && $ok { Some($name($v)) } else { None }
            }

            /// The number itself.
            pub fn get(self) -> Real {
                self.0
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = Real::deserialize(d)?;
                $name::new(v).ok_or_else(|| {
                    serde::de::Error::custom(format_args!("expected {}, found {}", $expected, v))
                })
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                self.0.serialize(s)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

bounded!(
    /// A finite number > 0 (lengths, densities, moduli, speeds).
    Positive, "a finite number > 0", |v| v > 0.0
);
bounded!(
    /// A finite number >= 0 (clearances, friction coefficients).
    NonNegative, "a finite number >= 0", |v| v >= 0.0
);
bounded!(
    /// A fraction strictly between 0 and 1 (ice concentration, safety factors).
    OpenFraction, "a number strictly between 0 and 1", |v| v > 0.0 && v < 1.0
);
bounded!(
    /// A probability, in [0, 1].
    Probability, "a probability in [0, 1]", |v| (0.0..=1.0).contains(&v)
);
bounded!(
    /// A coefficient of restitution, in (0, 1] (0 would need infinite damping).
    Restitution, "a coefficient of restitution in (0, 1]", |v| v > 0.0 && v <= 1.0
);
bounded!(
    /// Poisson's ratio of an isotropic solid, in (-1, 0.5).
    PoissonRatio, "a Poisson's ratio in (-1, 0.5)", |v| v > -1.0 && v < 0.5
);

bounded!(
    /// Any finite number (coordinates, temperatures).
    Finite, "a finite number", |v| !v.is_nan()
);
