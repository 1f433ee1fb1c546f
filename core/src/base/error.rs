//! Typed errors of building a simulation: each names what is wrong and by how much.

use alloc::format;
use alloc::string::String;

use crate::base::config::ConfigError;
use crate::base::lang::{Explain, Lang};

/// Why a formation's links cannot be built from the robots painted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FormationError {
    /// A hierarchy group colour that no robot is painted in.
    EmptyGroup {
        /// The group's `#rrggbb` colour.
        colour: String,
    },
}

impl core::fmt::Display for FormationError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for FormationError {
    fn explain(&self, lang: Lang) -> String {
        match (self, lang) {
            (Self::EmptyGroup { colour }, Lang::En) => {
                format!("hierarchy group {colour} has no robot painted in its colour")
            }
            (Self::EmptyGroup { colour }, Lang::Pt) => {
                format!("o grupo da hierarquia {colour} não tem nenhum robô pintado na sua cor")
            }
        }
    }
}

/// Why a simulation cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// A parameter out of its domain.
    Config(ConfigError),
    /// The robots do not fit the hierarchy.
    Formation(FormationError),
    /// A value over one of [`crate::base::limits`]' bounds (robots, waypoints, …).
    Limit(crate::base::limits::Exceeded),
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for BuildError {
    fn explain(&self, lang: Lang) -> String {
        match self {
            Self::Config(e) => e.explain(lang),
            Self::Formation(e) => e.explain(lang),
            Self::Limit(e) => match lang {
                Lang::En => format!("the world has {}", e.explain(lang)),
                Lang::Pt => format!("o mundo tem {}", e.explain(lang)),
            },
        }
    }
}

impl core::error::Error for FormationError {}
impl core::error::Error for BuildError {}

#[cfg(test)]
mod tests {
    use alloc::string::ToString;

    use super::{BuildError, FormationError};
    use crate::base::config::ConfigError;
    use crate::base::limits::{Exceeded, Limit, MAX_ROBOTS};

    #[test]
    fn every_build_error_says_what_is_wrong_in_words() {
        let group = FormationError::EmptyGroup {
            colour: "#12ab34".into(),
        };
        assert_eq!(
            group.to_string(),
            "hierarchy group #12ab34 has no robot painted in its colour"
        );
        assert_eq!(
            BuildError::Formation(group.clone()).to_string(),
            group.to_string()
        );
        let config = ConfigError::new(
            "robot.radius",
            "must be positive".into(),
            "tem de ser positivo".into(),
        );
        assert_eq!(
            BuildError::Config(config).to_string(),
            "key `robot.radius`: must be positive"
        );
        let limit = Exceeded {
            limit: Limit::Robots,
            value: 7,
        };
        assert_eq!(
            BuildError::Limit(limit).to_string(),
            alloc::format!("the world has 7 robots, over the limit of {MAX_ROBOTS} (MAX_ROBOTS)")
        );
    }
}
