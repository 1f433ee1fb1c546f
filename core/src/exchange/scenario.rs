//! Scenario files (std only): a `.toml` naming a bitmap and parameters, or a
//! bare `.png`/`.bmp` with thesis defaults. Every error names the file, and
//! where it can, the line and the key.

use std::fmt;
use std::format;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;

use crate::base::config::{Config, ConfigError};
use crate::base::lang::{Explain, Lang};
use crate::base::limits::{Exceeded, Limit};
use crate::step::sim::{BuildError, Simulation};
use crate::world::bitmap::{self, Palette, World, WorldError};

/// Why bitmap bytes do not make a world.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BitmapError {
    /// Neither PNG nor BMP bytes.
    NotAnImage,
    /// An image of another format (its name).
    Format(String),
    /// A PNG or BMP that does not decode (the decoder's words).
    Broken(String),
    /// Larger than a bitmap may be.
    Limit(Exceeded),
    /// Decoded, but not a world (no leader, a robot in a wall, …).
    World(WorldError),
    /// The scenario's group colours do not parse.
    Config(ConfigError),
    /// A PNG could not be written (the encoder's words).
    Encode(String),
}

impl fmt::Display for BitmapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for BitmapError {
    fn explain(&self, lang: Lang) -> String {
        let pt = lang == Lang::Pt;
        match self {
            Self::NotAnImage => lang
                .pick("not a PNG or BMP image", "não é uma imagem PNG nem BMP")
                .into(),
            Self::Format(name) if pt => {
                format!("é uma imagem {name}; só se leem imagens PNG e BMP")
            }
            Self::Format(name) => format!("is a {name} image; only PNG and BMP are read"),
            // The decoder's and the encoder's words, in English either way.
            Self::Broken(e) if pt => format!("imagem danificada: {e}"),
            Self::Broken(e) => format!("broken image: {e}"),
            Self::Limit(e) if pt => format!("imagem demasiado grande: {}", e.explain(lang)),
            Self::Limit(e) => format!("image too large: {e}"),
            Self::World(e) => e.explain(lang),
            Self::Config(e) => e.explain(lang),
            Self::Encode(e) if pt => format!("não é possível codificar o PNG: {e}"),
            Self::Encode(e) => format!("cannot encode the PNG: {e}"),
        }
    }
}

impl std::error::Error for BitmapError {}

/// A scenario that could not be loaded: file, line, key and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// The file at fault.
    pub file: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Dotted key, when the fault is one parameter.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        f.write_str(": ")?;
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ScenarioError {}

impl ScenarioError {
    /// A scenario of `file` that names no bitmap.
    #[must_use]
    pub fn no_world(file: &Path) -> Self {
        Self {
            file: file.to_path_buf(),
            line: None,
            key: Some("world".into()),
            message: "missing: name the bitmap, e.g. world = \"test8.png\"".into(),
        }
    }

    /// An error about the file as a whole (no line, no key).
    #[must_use]
    pub fn file(file: &Path, message: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            line: None,
            key: None,
            message: message.into(),
        }
    }
}

/// A loaded scenario: its parameters and its decoded world.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Where it came from.
    pub path: PathBuf,
    /// Parameters.
    pub config: Config,
    /// The bitmap's world.
    pub world: World,
    /// The bitmap file.
    pub bitmap_path: PathBuf,
}

fn read_limited(path: &Path, limit: Limit) -> Result<Vec<u8>, ScenarioError> {
    crate::exchange::capped::read(path, limit).map_err(|e| ScenarioError::file(path, e))
}

/// Decodes PNG or BMP bytes into (width, height, RGBA8), within the bitmap
/// limits: the header's size is checked before any pixel is decoded.
///
/// # Errors
/// Not a PNG/BMP, corrupt, or larger than [`crate::base::limits::MAX_SIDE`] or
/// [`crate::base::limits::MAX_DECODED_BYTES`].
pub fn decode_bitmap(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), BitmapError> {
    Limit::BitmapFileBytes
        .check_count(bytes.len())
        .map_err(BitmapError::Limit)?;
    let format = image::guess_format(bytes).map_err(|_| BitmapError::NotAnImage)?;
    if !matches!(format, image::ImageFormat::Png | image::ImageFormat::Bmp) {
        return Err(BitmapError::Format(format!("{format:?}")));
    }
    // The header alone first (no pixel is decoded), so an oversized side is
    // named with its value.
    let (w, h) = image::ImageReader::with_format(std::io::Cursor::new(bytes), format)
        .into_dimensions()
        .map_err(|e| decode_error(&e))?;
    for side in [w, h] {
        Limit::BitmapSide
            .check(u64::from(side))
            .map_err(BitmapError::Limit)?;
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(bitmap::MAX_SIDE);
    limits.max_image_height = Some(bitmap::MAX_SIDE);
    limits.max_alloc = Some(crate::base::limits::MAX_DECODED_BYTES);
    let mut reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| decode_error(&e))?;
    let rgba = img.to_rgba8();
    Ok((rgba.width(), rgba.height(), rgba.into_raw()))
}

/// The decoder's error in our words: its limits become [`BitmapError::Limit`].
fn decode_error(e: &image::ImageError) -> BitmapError {
    match e {
        image::ImageError::Limits(_) => BitmapError::Limit(Exceeded {
            limit: Limit::DecodedBytes,
            value: crate::base::limits::MAX_DECODED_BYTES + 1,
        }),
        e => BitmapError::Broken(e.to_string()),
    }
}

/// Encodes RGBA8 as PNG bytes.
///
/// # Errors
/// When the buffer does not match the size.
pub fn encode_png(width: u32, height: u32, rgba: Vec<u8>) -> Result<Vec<u8>, BitmapError> {
    let img = image::RgbaImage::from_raw(width, height, rgba)
        .ok_or(BitmapError::World(WorldError::BadBuffer))?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| BitmapError::Encode(e.to_string()))?;
    Ok(out.into_inner())
}

/// The 1-based line of byte `offset` in `text`.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()
        .iter()
        .take(offset)
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Finds the line defining dotted `key` (`table.field` or `table.inline.field`).
fn locate_key(text: &str, key: &str) -> Option<usize> {
    let segments: Vec<&str> = key.split('.').filter(|s| !s.is_empty()).collect();
    let (&last, tables) = segments.split_last()?;
    let mut table = String::new();
    let wanted_table = tables.first().copied().unwrap_or("");
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(header) = line.strip_prefix('[') {
            table = header
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
            continue;
        }
        let in_table = table == wanted_table || (tables.is_empty() && table.is_empty());
        if !in_table {
            continue;
        }
        let starts = |name: &str| {
            line.strip_prefix(name)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        };
        // `field = …` directly, or inside an inline table `inline = { field = … }`.
        if tables.len() <= 1 && starts(last) {
            return Some(n + 1);
        }
        if tables.len() == 2 && starts(tables[1]) && line.contains(last) {
            return Some(n + 1);
        }
    }
    None
}

/// Parses scenario TOML text; `file` is only for messages.
///
/// # Errors
/// Syntax errors, unknown keys, wrong types and out-of-range values, with line and key.
pub fn parse_config(text: &str, file: &Path) -> Result<Config, ScenarioError> {
    let de = toml::Deserializer::new(text);
    let config: Config = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let line = inner.span().map(|s| line_of(text, s.start));
        let key = (!path.is_empty() && path != ".").then_some(path);
        ScenarioError {
            file: file.to_path_buf(),
            line,
            key,
            message: inner.message().to_string(),
        }
    })?;
    config.validate().map_err(|e| ScenarioError {
        file: file.to_path_buf(),
        line: locate_key(text, &e.key),
        key: Some(e.key),
        message: e.message,
    })?;
    Ok(config)
}

/// Reads the script law `config.controller.script` names — relative to the
/// folder of `scenario` (the scenario file), or absolute — into
/// `controller.source`, which is what the step compiles. Nothing to do
/// without a script path; a path always wins over an older text, so
/// `--set controller.script=OTHER` takes the other file.
///
/// # Errors
/// A script file that cannot be read, is too large or is not UTF-8, named
/// with the key.
pub fn read_script(config: &mut Config, scenario: &Path) -> Result<(), ScenarioError> {
    let Some(script) = config.controller.script.as_deref() else {
        return Ok(());
    };
    let path = scenario.parent().unwrap_or(Path::new(".")).join(script);
    let named = |e: ScenarioError| ScenarioError {
        key: Some("controller.script".into()),
        ..e
    };
    let bytes = read_limited(&path, Limit::ScenarioFileBytes).map_err(named)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| named(ScenarioError::file(&path, "is not UTF-8 text")))?;
    config.controller.source = Some(text);
    Ok(())
}

/// Decodes the bitmap at `path` into a world under `config`.
///
/// # Errors
/// Unreadable or broken image, no leader, a robot in an obstacle.
pub fn load_world(path: &Path, config: &Config) -> Result<World, ScenarioError> {
    let (w, h, rgba) = read_bitmap(path)?;
    world_from_image(w, h, &rgba, config).map_err(|e| ScenarioError::file(path, e.to_string()))
}

/// The scenario file at `path` as a share link's contents: its parameters,
/// its bitmap read as a class map, nothing recorded — what a room, a lesson
/// or a link starts from.
///
/// # Errors
/// The scenario's or its bitmap's, naming the file.
pub fn load_shared(path: &Path) -> Result<crate::exchange::share::Shared, ScenarioError> {
    let scenario = Scenario::load(path)?;
    let (w, h, rgba) = read_bitmap(&scenario.bitmap_path)?;
    let palette = Palette::new(scenario.config.group_colours());
    let map = bitmap::ClassMap::from_rgba(w, h, &rgba, &palette)
        .map_err(|e| ScenarioError::file(&scenario.bitmap_path, e.to_string()))?;
    Ok(crate::exchange::share::Shared {
        config: scenario.config,
        map,
        resume: None,
        steps: 0,
        events: Vec::new(),
    })
}

/// Reads and decodes the bitmap at `path` into (width, height, RGBA8), within
/// the file and bitmap limits: what [`load_world`] reads, for callers that
/// build many worlds of one bitmap (a parameter sweep).
///
/// # Errors
/// Unreadable, too large, or not a PNG/BMP.
pub fn read_bitmap(path: &Path) -> Result<(u32, u32, Vec<u8>), ScenarioError> {
    let bytes = read_limited(path, Limit::BitmapFileBytes)?;
    decode_bitmap(&bytes).map_err(|e| ScenarioError::file(path, e.to_string()))
}

/// Turns decoded RGBA into a world under `config` (its palette, robot kind, radius, scale).
///
/// # Errors
/// A bad group colour or a world error.
pub fn world_from_image(
    w: u32,
    h: u32,
    rgba: &[u8],
    config: &Config,
) -> Result<World, BitmapError> {
    if let Some(hc) = &config.hierarchy {
        for g in &hc.groups {
            crate::base::config::parse_hex_color(g).map_err(BitmapError::Config)?;
        }
    }
    let groups = config.group_colours();
    bitmap::world_from_rgba(
        w,
        h,
        rgba,
        config.meters_per_pixel,
        &Palette::new(groups),
        config.robot.kind,
        config.robot.radius,
    )
    .map_err(BitmapError::World)
}

impl Scenario {
    /// Loads a `.toml` scenario or a bare `.png`/`.bmp` world.
    ///
    /// # Errors
    /// Any problem with either file, named.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("toml") => {
                let bytes = read_limited(path, Limit::ScenarioFileBytes)?;
                let text = String::from_utf8(bytes)
                    .map_err(|_| ScenarioError::file(path, "is not UTF-8 text"))?;
                let mut config = parse_config(&text, path)?;
                read_script(&mut config, path)?;
                let Some(world) = config.world.as_deref() else {
                    return Err(ScenarioError::no_world(path));
                };
                let bitmap_path = path.parent().unwrap_or(Path::new(".")).join(world);
                let world = load_world(&bitmap_path, &config)?;
                Ok(Self {
                    path: path.to_path_buf(),
                    config,
                    world,
                    bitmap_path,
                })
            }
            Some("png" | "bmp") => {
                let mut config = Config::default();
                config.name = path
                    .file_stem()
                    .map_or_else(|| "world".into(), |s| s.to_string_lossy().into_owned());
                let world = load_world(path, &config)?;
                Ok(Self {
                    path: path.to_path_buf(),
                    config,
                    world,
                    bitmap_path: path.to_path_buf(),
                })
            }
            _ => Err(ScenarioError::file(
                path,
                "is not a scenario: expected a .toml, .png or .bmp file",
            )),
        }
    }

    /// A simulation of this scenario.
    ///
    /// # Errors
    /// Parameters and world that do not fit together (e.g. an empty hierarchy group).
    pub fn simulation(&self) -> Result<Simulation, ScenarioError> {
        Simulation::new(&self.config, self.world.clone()).map_err(|e| match e {
            BuildError::Config(c) => ScenarioError {
                file: self.path.clone(),
                line: None,
                key: Some(c.key),
                message: c.message,
            },
            e => ScenarioError::file(&self.bitmap_path, alloc::format!("{e}")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_key_names_line_and_key() {
        let text = "name = \"x\"\n[robot]\nradius = 0.3\nwheels = 4\n";
        let e = parse_config(text, Path::new("w.toml")).expect_err("unknown key");
        assert_eq!(e.line, Some(4), "{e}");
        assert!(e.message.contains("wheels"), "{e}");
    }

    #[test]
    fn wrong_type_names_line_and_key() {
        let text = "[potential]\nkind = \"log\"\nleader = { xi = \"big\", d0 = 6.0, d1 = 100.0 }\n";
        let e = parse_config(text, Path::new("w.toml")).expect_err("wrong type");
        assert_eq!(e.line, Some(3), "{e}");
        assert_eq!(e.key.as_deref(), Some("potential.leader.xi"), "{e}");
    }

    #[test]
    fn out_of_range_value_names_line_and_key() {
        let text = "dt = 0.01\n[robot]\nmass = 1.0\nradius = -2\n";
        let e = parse_config(text, Path::new("w.toml")).expect_err("negative radius");
        assert_eq!(
            (e.line, e.key.as_deref()),
            (Some(4), Some("robot.radius")),
            "{e}"
        );
    }

    #[test]
    fn missing_keys_take_defaults() {
        let c = parse_config("[leader]\nspeed = 2.0\n", Path::new("w.toml")).expect("valid");
        assert_eq!(c.leader.speed, 2.0);
        assert_eq!(c.leader.eta, Config::default().leader.eta);
    }

    #[test]
    fn a_key_is_found_on_its_own_line_in_its_own_table() {
        let text = "name = \"x\"\n\
                    [robot]\n\
                    radius = 0.3\n\
                    [potential]\n\
                    radius_like = 1\n\
                    leader = { xi = 1.0, d0 = 2.0 }\n\
                    vehicle = { xi = 3.0 }\n\
                    [[weird]]\n\
                    d0 = 1\n";
        assert_eq!(locate_key(text, "name"), Some(1));
        assert_eq!(locate_key(text, "robot.radius"), Some(3));
        assert_eq!(locate_key(text, "potential.leader.d0"), Some(6));
        assert_eq!(locate_key(text, "potential.vehicle.xi"), Some(7));
        assert_eq!(
            locate_key(text, "potential.vehicle.d0"),
            None,
            "not on vehicle's line"
        );
        assert_eq!(
            locate_key(text, "potential.radius"),
            None,
            "a longer name is another key"
        );
        assert_eq!(
            locate_key(text, "weird.d0"),
            Some(9),
            "an array-of-tables header"
        );
        assert_eq!(locate_key(text, "robot.mass"), None);
        assert_eq!(locate_key(text, ""), None);
        assert_eq!(line_of("a\nb\nc", 0), 1);
        assert_eq!(line_of("a\nb\nc", 2), 2);
        assert_eq!(line_of("a\nb\nc", 4), 3);
    }

    #[test]
    fn an_out_of_range_value_names_its_line_and_key() {
        let text = "steps = 10\n\n[robot]\nradius = -1.0\n";
        let e = parse_config(text, Path::new("s.toml")).expect_err("a negative radius");
        assert_eq!((e.line, e.key.as_deref()), (Some(4), Some("robot.radius")));
        assert_eq!(e.file, Path::new("s.toml"));
    }

    #[test]
    fn png_bytes_round_trip_and_others_are_refused_by_name() {
        let rgba: Vec<u8> = (0..2 * 3 * 4)
            .map(|i| u8::try_from(i * 10).expect("small"))
            .collect();
        let png = encode_png(2, 3, rgba.clone()).expect("encodes");
        assert_eq!(decode_bitmap(&png), Ok((2, 3, rgba)));
        assert!(matches!(
            encode_png(2, 3, alloc::vec![0; 5]),
            Err(BitmapError::World(WorldError::BadBuffer))
        ));
        assert!(matches!(
            decode_bitmap(b"not an image at all"),
            Err(BitmapError::NotAnImage)
        ));
        let gif = b"GIF89a\x01\x00\x01\x00\x00\x00\x00;";
        assert!(matches!(decode_bitmap(gif), Err(BitmapError::Format(f)) if f == "Gif"));
    }

    #[test]
    fn errors_read_as_their_file_line_key_and_message() {
        let e = |line, key: Option<&str>| ScenarioError {
            file: PathBuf::from("w.toml"),
            line,
            key: key.map(String::from),
            message: "must be positive".into(),
        };
        assert_eq!(
            e(Some(4), Some("robot.radius")).to_string(),
            "w.toml:4: key `robot.radius`: must be positive"
        );
        assert_eq!(e(None, None).to_string(), "w.toml: must be positive");
        assert_eq!(
            BitmapError::NotAnImage.to_string(),
            "not a PNG or BMP image"
        );
        assert_eq!(
            BitmapError::Format("Gif".into()).to_string(),
            "is a Gif image; only PNG and BMP are read"
        );
        assert_eq!(
            BitmapError::Encode("no room".into()).to_string(),
            "cannot encode the PNG: no room"
        );
    }

    #[test]
    fn the_decoder_s_limit_is_reported_as_past_the_decoded_size_limit() {
        use image::error::{LimitError, LimitErrorKind};
        let e =
            image::ImageError::Limits(LimitError::from_kind(LimitErrorKind::InsufficientMemory));
        let BitmapError::Limit(exceeded) = decode_error(&e) else {
            panic!("not a limit: {:?}", decode_error(&e));
        };
        assert_eq!(exceeded.limit, Limit::DecodedBytes);
        assert!(
            exceeded.value > crate::base::limits::MAX_DECODED_BYTES,
            "{exceeded:?}"
        );
        assert!(Limit::DecodedBytes.check(exceeded.value).is_err());
    }

    #[test]
    fn a_root_error_names_no_key_and_a_table_s_key_is_not_found_at_the_root() {
        let e = parse_config("= broken\n", Path::new("w.toml")).expect_err("not TOML");
        assert_eq!((e.line, e.key.as_deref()), (Some(1), None), "{e}");
        // The root's `radius` is not `robot.radius`.
        let text = "radius = 1\n[robot]\nradius = 2\n";
        assert_eq!(locate_key(text, "robot.radius"), Some(3));
    }

    #[test]
    fn files_are_read_only_when_they_are_files() {
        let dir =
            std::env::temp_dir().join(alloc::format!("formica-scenario-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let e = read_limited(&dir, Limit::ScenarioFileBytes).expect_err("a folder");
        assert_eq!(e.message, "is not a file");
        let file = dir.join("a.toml");
        std::fs::write(&file, "steps = 3\n").expect("written");
        assert_eq!(
            read_limited(&file, Limit::ScenarioFileBytes).as_deref(),
            Ok(&b"steps = 3\n"[..])
        );
        std::fs::remove_dir_all(&dir).expect("removed");
    }

    #[test]
    fn a_scenario_loads_from_its_toml_or_from_a_bare_bitmap() {
        let worlds = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds");
        let toml = Scenario::load(&worlds.join("test1.toml")).expect("test1 loads");
        assert_eq!(toml.config.name, "test1");
        assert_eq!(
            toml.bitmap_path,
            worlds.join("free-5.png"),
            "beside the TOML"
        );
        assert_eq!(toml.world.robots.len(), 5);
        let png = Scenario::load(&worlds.join("free-3.png")).expect("free-3 loads");
        assert_eq!(png.config.name, "free-3");
        assert_eq!(png.world.robots.len(), 3);
        let e = Scenario::load(&worlds.join("README.md")).expect_err("not a scenario");
        assert!(e.message.contains("is not a scenario"), "{e}");
    }
}
