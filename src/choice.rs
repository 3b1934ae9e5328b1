//! Names of the library's fixed choices (physics engine, bag flavour, loop mode, ...): one
//! lowercase name per value, the same in config files and on the command line.
//!
//! A choice implements [`Choice`] through [`choice!`], which also gives it
//! [`std::fmt::Display`] (the name) and [`std::str::FromStr`] (from the name, failing with
//! [`UnknownChoice`], which lists the accepted names).

/// A value from a fixed set, each with a lowercase name.
pub trait Choice: Copy + Sized + 'static {
    /// What is being chosen, for messages (for example "physics engine").
    const WHAT: &'static str;
    /// Every value, in the order they are listed to users.
    const ALL: &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;
}

/// A name that is none of a choice's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{given}`: expected one of {}", .accepted.join(", "))]
pub struct UnknownChoice {
    /// What was being chosen ([`Choice::WHAT`]).
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The names accepted.
    pub accepted: Vec<&'static str>,
}

/// The value of `T` named `name` (exactly: names are lowercase).
pub fn parse<T: Choice>(name: &str) -> Result<T, UnknownChoice> {
    T::ALL
        .iter()
        .copied()
        .find(|v| v.name() == name)
        .ok_or_else(|| UnknownChoice {
            what: T::WHAT,
            given: name.to_string(),
            accepted: T::ALL.iter().map(|v| v.name()).collect(),
        })
}

/// Implements [`Choice`], `Display` and `FromStr` for an enum from its values and names,
/// listed in the order users see them. The match makes a variant without a name an error.
macro_rules! choice {
    ($t:ty, $what:literal, { $($v:path => $name:literal),+ $(,)? }) => {
        impl $crate::choice::Choice for $t {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$($v),+];
            fn name(self) -> &'static str {
                match self {
                    $($v => $name),+
                }
            }
        }

        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::choice::Choice::name(*self))
            }
        }

        impl ::std::str::FromStr for $t {
            type Err = $crate::choice::UnknownChoice;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $crate::choice::parse(s)
            }
        }
    };
}
pub(crate) use choice;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{PdScheme, ReferenceVelocity, Seam};
    use crate::motion::holistic::{Hands, Placement};
    use crate::motion::LoopMode;
    use crate::record::Distro;
    use crate::ros::Mapping;
    use crate::sim::Engine;
    use serde::{de::DeserializeOwned, Serialize};
    use std::fmt::Debug;
    use std::str::FromStr;

    /// Every value's name parses back to it and is what `Display` writes.
    fn round_trips<T>() -> Vec<&'static str>
    where
        T: Choice + Debug + PartialEq + FromStr<Err = UnknownChoice> + std::fmt::Display,
    {
        for &v in T::ALL {
            assert_eq!(v.to_string(), v.name());
            assert_eq!(v.name().parse::<T>(), Ok(v), "{v:?}");
        }
        T::ALL.iter().map(|v| v.name()).collect()
    }

    /// The names are the ones config files use (serde).
    fn serde_agrees<T: Choice + Debug + PartialEq + Serialize + DeserializeOwned>() {
        for &v in T::ALL {
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, format!("\"{}\"", v.name()));
            assert_eq!(serde_json::from_str::<T>(&json).unwrap(), v);
        }
    }

    #[test]
    fn names_round_trip_in_the_listed_order() {
        assert_eq!(round_trips::<Engine>(), ["articulated", "rapier"]);
        assert_eq!(round_trips::<Distro>(), ["jazzy", "humble"]);
        assert_eq!(round_trips::<LoopMode>(), ["none", "wrap", "restart"]);
        assert_eq!(round_trips::<PdScheme>(), ["implicit", "stable_pd"]);
        assert_eq!(round_trips::<Seam>(), ["blend", "restart"]);
        assert_eq!(round_trips::<ReferenceVelocity>(), ["motion", "zero"]);
        assert_eq!(round_trips::<Hands>(), ["auto", "right", "left", "both"]);
        assert_eq!(round_trips::<Placement>(), ["recorded", "neutral"]);
        assert_eq!(round_trips::<Mapping>(), ["enhanced", "cyclone"]);
    }

    #[test]
    fn names_are_the_serde_names() {
        serde_agrees::<Engine>();
        serde_agrees::<Distro>();
        serde_agrees::<LoopMode>();
        serde_agrees::<Mapping>();
        serde_agrees::<PdScheme>();
        serde_agrees::<Seam>();
        serde_agrees::<ReferenceVelocity>();
    }

    #[test]
    fn an_unknown_name_lists_the_accepted_ones() {
        let e = "Rapier".parse::<Engine>().unwrap_err();
        assert_eq!(
            e,
            UnknownChoice {
                what: "physics engine",
                given: "Rapier".into(),
                accepted: vec!["articulated", "rapier"],
            }
        );
        assert_eq!(
            e.to_string(),
            "unknown physics engine `Rapier`: expected one of articulated, rapier"
        );
        assert!("".parse::<Distro>().is_err());
    }
}
