//! What a scenario argument names — a `.toml` or bitmap file, TOML text, a
//! bitmap's bytes or pixels, a share link — read into where a run starts:
//! its parameters and its bitmap, kept apart until the run is built, so a
//! setting that changes what the bitmap means (a group colour, the scale)
//! reads the same pixels again, as `formica run --set` does.

use std::path::{Path, PathBuf};

use formica_core::bitmap::{ClassMap, Palette};
use formica_core::config::Config;
use formica_core::scenario::{self, Scenario, ScenarioError};
use formica_core::session::{Session, SessionError};

/// The name messages give TOML text that came from no file.
pub const TOML_TEXT: &str = "<toml text>";
/// The name messages give pixels that came from no file.
pub const PIXELS: &str = "<pixels>";

/// A run's start before it is built: parameters and pixels.
#[derive(Clone, Debug)]
pub struct Start {
    /// The parameters.
    pub config: Config,
    /// The bitmap as (width, height, RGBA8).
    pub bitmap: (u32, u32, Vec<u8>),
    /// The scenario file, or where TOML text stands: a script it names is
    /// found beside it.
    pub file: PathBuf,
    /// The bitmap's file, for messages about the world.
    pub bitmap_file: PathBuf,
}

impl Start {
    /// A `.toml` scenario, or a bare `.png`/`.bmp` world with the defaults.
    ///
    /// # Errors
    /// Either file's problem, named as `formica run` names it.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let loaded = Scenario::load(path)?;
        let bitmap = scenario::read_bitmap(&loaded.bitmap_path)?;
        Ok(Self {
            config: loaded.config,
            bitmap,
            file: loaded.path,
            bitmap_file: loaded.bitmap_path,
        })
    }

    /// Scenario TOML text, its `world` (and any `controller.script`) read
    /// from `base`.
    ///
    /// # Errors
    /// The text's problem with its line and key, or the bitmap's.
    pub fn from_toml(text: &str, base: &Path) -> Result<Self, ScenarioError> {
        let named = Path::new(TOML_TEXT);
        let mut config = scenario::parse_config(text, named)?;
        let file = base.join(TOML_TEXT);
        scenario::read_script(&mut config, &file)?;
        let Some(world) = config.world.as_deref() else {
            return Err(ScenarioError::no_world(named));
        };
        let bitmap_file = base.join(world);
        let bitmap = scenario::read_bitmap(&bitmap_file)?;
        Ok(Self {
            config,
            bitmap,
            file,
            bitmap_file,
        })
    }

    /// A PNG's or BMP's bytes, under the default parameters.
    ///
    /// # Errors
    /// Bytes that are neither, or too large a bitmap.
    pub fn from_bitmap_bytes(bytes: &[u8]) -> Result<Self, ScenarioError> {
        let bitmap = scenario::decode_bitmap(bytes)
            .map_err(|e| ScenarioError::file(Path::new(PIXELS), e.to_string()))?;
        Ok(Self::from_rgba(bitmap))
    }

    /// Pixels in the bitmap convention, as (width, height, RGBA8), under the
    /// default parameters.
    #[must_use]
    pub fn from_rgba(bitmap: (u32, u32, Vec<u8>)) -> Self {
        let mut config = Config::default();
        config.name = "world".into();
        Self {
            config,
            bitmap,
            file: PathBuf::from(PIXELS),
            bitmap_file: PathBuf::from(PIXELS),
        }
    }

    /// The script law the parameters name, read again (after a setting
    /// changed `controller.script`).
    ///
    /// # Errors
    /// A script file that cannot be read.
    pub fn reread_script(&mut self) -> Result<(), ScenarioError> {
        scenario::read_script(&mut self.config, &self.file)
    }

    /// The bitmap classified under the parameters' palette (its group
    /// colours, checked with the parameters).
    ///
    /// # Errors
    /// A bitmap of a size no world has.
    pub fn class_map(&self) -> Result<ClassMap, ScenarioError> {
        let (w, h, rgba) = &self.bitmap;
        ClassMap::from_rgba(*w, *h, rgba, &Palette::new(self.config.group_colours()))
            .map_err(|e| ScenarioError::file(&self.bitmap_file, e.to_string()))
    }

    /// The run at step 0.
    ///
    /// # Errors
    /// Parameters and world that do not fit together, named as the file's.
    pub fn session(&self) -> Result<Session, ScenarioError> {
        let map = self.class_map()?;
        Session::new(self.config.clone(), map).map_err(|e| match e {
            SessionError::Config(c) => ScenarioError {
                file: self.file.clone(),
                line: None,
                key: Some(c.key),
                message: c.message,
            },
            e => ScenarioError::file(&self.bitmap_file, e.to_string()),
        })
    }
}

/// What a string argument is: a share link, TOML text, or a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextKind {
    /// A whole URL with `#s=`, or the link text alone.
    Link,
    /// Scenario TOML.
    Toml,
    /// A file's path.
    Path,
}

/// Reads a string argument: a URL holding `#s=` is a link; text with a
/// line break or an `=` is TOML; a long run of the link alphabet
/// (base64url, no dot, no slash) is a link's text alone; anything else is
/// a path.
#[must_use]
pub fn kind_of(text: &str) -> TextKind {
    let t = text.trim();
    if t.contains("#s=") {
        TextKind::Link
    } else if t.contains('\n') || t.contains('=') {
        TextKind::Toml
    } else if t.len() >= 16
        && t.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
    {
        TextKind::Link
    } else {
        TextKind::Path
    }
}
