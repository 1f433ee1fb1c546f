//! The `formica` command line: `formica run SCENARIO [options]`. Bad input
//! exits with status 2 and one line `error: …`; nothing panics. Each command
//! fails with its own error type ([`RunError`], [`ServeError`],
//! [`BenchError`], [`SweepError`], [`ArenaError`]); [`CliError`] gathers
//! them and gives the exit status.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Parser, Subcommand};
use formica_core::config::TrackingMode;
use formica_core::limits::{Exceeded, Limit};
use formica_core::scenario::{BitmapError, Scenario, ScenarioError};
use formica_core::session::{Session, SessionError};
use formica_core::share::ShareError;

use crate::arena::ArenaError;
use std::fmt::Write as _;

use crate::bench::BenchError;
use crate::figure::{self, FigureOptions};
use crate::gif::GifError;
use crate::output::OutputError;
use crate::runner;
use crate::serve::ServeError;
use crate::settings::SettingError;
use crate::sweep::SweepError;
use crate::terminal::{escape, escape_but_newlines};

/// Why a `formica` command fails: each command's own error, or the command
/// line itself.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The arguments do not parse, or `--help`/`--version` was asked for
    /// (clap prints these itself).
    #[error(transparent)]
    Usage(#[from] clap::Error),
    /// `formica run`.
    #[error(transparent)]
    Run(#[from] RunError),
    /// `formica serve`.
    #[error(transparent)]
    Serve(#[from] ServeError),
    /// `formica bench`.
    #[error(transparent)]
    Bench(#[from] BenchError),
    /// `formica sweep` and its helpers.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// `formica arena` and its report.
    #[error(transparent)]
    Arena(#[from] ArenaError),
    /// `formica lesson`.
    #[error(transparent)]
    Lesson(ScenarioError),
    /// `formica lesson ID --html`.
    #[error(transparent)]
    Offline(#[from] crate::offline::OfflineError),
    /// `formica class-load`.
    #[error(transparent)]
    ClassLoad(#[from] crate::class::load::LoadError),
}

impl CliError {
    /// The exit status: 2 for every refusal, as README.md promises — bad
    /// input, a file that cannot be read or written, a port in use — and
    /// clap's own for the command line (2 for bad arguments, 0 for `--help`
    /// and `--version`). A run that stopped early is no error: its report
    /// says so and it exits 0; a sweep's incomplete tables have
    /// [`crate::sweep::Status`]es of their own.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Usage(e) => u8::try_from(e.exit_code()).unwrap_or(2),
            Self::Run(_)
            | Self::Serve(_)
            | Self::Bench(_)
            | Self::Sweep(_)
            | Self::Arena(_)
            | Self::Lesson(_)
            | Self::Offline(_)
            | Self::ClassLoad(_) => 2,
        }
    }
}

/// Why `formica run` fails.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Neither a scenario nor a link.
    #[error("name a SCENARIO file or give --url")]
    NoScenario,
    /// `--threads 0`.
    #[error("--threads 0: a step needs at least one thread")]
    NoThreads,
    /// The thread pool cannot be made.
    #[error("--threads {threads}: {why}")]
    Pool {
        /// The count asked for.
        threads: usize,
        /// Why rayon could not make it.
        why: String,
    },
    /// More steps than a run may take.
    #[error("--steps: {0}")]
    Steps(#[source] Exceeded),
    /// The control law failed (a script's error, or its operations limit).
    #[error("step {step}: {why}")]
    Law {
        /// The step on which it failed.
        step: u64,
        /// What failed, where (robot, line, column).
        why: String,
    },
    /// The scenario, or its bitmap, does not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A `--set` refused.
    #[error("--set {text}: {fault}")]
    Set {
        /// The `--set` as given.
        text: String,
        /// What is wrong with it.
        #[source]
        fault: SettingError,
    },
    /// The `--set` values do not fit together, or the scenario's own parameters.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// The file of `--url @FILE` cannot be read.
    #[error("--url {url}: cannot read: {source}")]
    LinkFile {
        /// The `--url` as given.
        url: String,
        /// The system's words.
        source: std::io::Error,
    },
    /// A link longer than a link may be.
    #[error("--url {url}: {source}")]
    LinkSize {
        /// The `--url` as given.
        url: String,
        /// The bound.
        source: Exceeded,
    },
    /// The file of `--url @FILE` holds no text.
    #[error("--url {url}: is not text")]
    LinkNotText {
        /// The `--url` as given.
        url: String,
    },
    /// A link that does not decode.
    #[error("--url: {0}")]
    Link(#[source] ShareError),
    /// A decoded link that makes no session.
    #[error("--url: {0}")]
    Replay(#[source] SessionError),
    /// A replayed input that does not apply at its step.
    #[error(transparent)]
    Step(#[from] SessionError),
    /// An output refused or not written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The GIF cannot be written.
    #[error("{}: {source}", .path.display())]
    Gif {
        /// The GIF.
        path: PathBuf,
        /// What went wrong.
        source: GifError,
    },
    /// The figure does not encode.
    #[error("{}: {source}", .path.display())]
    Png {
        /// The PNG.
        path: PathBuf,
        /// The encoder's words.
        source: BitmapError,
    },
    /// The metrics do not serialise (never: they are plain data).
    #[error("the metrics: {0}")]
    Json(#[from] serde_json::Error),
}

/// A bare simulation's steps cannot fail.
impl From<core::convert::Infallible> for RunError {
    fn from(never: core::convert::Infallible) -> Self {
        match never {}
    }
}

/// Why a `--header-timeout` or `--stall-timeout` is refused.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum SecondsError {
    /// Not a number.
    #[error("{0}: not a number of seconds")]
    NotANumber(String),
    /// Zero, negative, or over a day.
    #[error("{0}: seconds must be over 0 and at most 86400")]
    OutOfRange(String),
}

/// Formica: robot formations held by potential fields, run headless.
#[derive(Debug, Parser)]
#[command(name = "formica", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario (.toml, or a bare .png/.bmp world) and report on it.
    Run(RunArgs),
    /// Serve the web page (a folder) on a local address.
    Serve(ServeArgs),
    /// Time the step on a reproducible swarm (a benchmark, not a test).
    Bench(crate::bench::BenchArgs),
    /// Run a scenario over a grid of parameters and seeds, one CSV row a run
    /// (`formica sweep merge` joins shards, `formica sweep plot` draws a heat map).
    Sweep(crate::sweep::SweepCommand),
    /// Run every scenario × controller × safety filter × seed and score them
    /// (`formica arena report` scores a table already written).
    Arena(crate::arena::ArenaCommand),
    /// Lessons: `formica lesson check FILE…` checks lesson files, `play`
    /// tries a step, `formica lesson ID --html OUT.html` writes one as a page.
    Lesson(crate::lesson::LessonCommand),
    /// Simulated students against a class server (`formica serve --class`):
    /// they join, drive, drop and come back; the report counts desyncs and
    /// times inputs from sent to confirmed.
    ClassLoad(crate::class::load::LoadArgs),
}

/// `formica serve` options.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Folder to serve.
    #[arg(default_value = "web")]
    pub dir: PathBuf,
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8000")]
    pub address: String,
    /// Connections served at once; more wait their turn.
    #[arg(long, value_name = "N", default_value = "512", value_parser = clap::value_parser!(u32).range(1..))]
    pub max_connections: u32,
    /// Seconds a request's headers may take to arrive; an idle keep-alive
    /// connection is closed after as long.
    #[arg(long, value_name = "SECS", default_value = "10", value_parser = seconds)]
    pub header_timeout: Duration,
    /// Seconds a connection may go with nothing sent or received.
    #[arg(long, value_name = "SECS", default_value = "30", value_parser = seconds)]
    pub stall_timeout: Duration,
    /// Also serve classes: rooms where each student's browser steers a
    /// body of one shared world, in lockstep (the WebSocket at /class/ws).
    #[arg(long)]
    pub class: bool,
    /// Where the class's rooms are kept, so a restart brings them back
    /// (with --class; without it, rooms live in memory only).
    #[arg(long, value_name = "DIR", requires = "class")]
    pub rooms: Option<PathBuf>,
    /// Rooms open at once (with --class).
    #[arg(long, value_name = "N", default_value = "64", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub max_rooms: u32,
    /// Clients in one room: students, teacher and projectors (with --class).
    #[arg(long, value_name = "N", default_value = "250", value_parser = clap::value_parser!(u32).range(1..=10000))]
    pub max_room_clients: u32,
    /// Class WebSockets open at once, over every room (with --class).
    #[arg(long, value_name = "N", default_value = "900", value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub max_sockets: u32,
    /// Seconds a class client may send nothing before it is closed (with --class).
    #[arg(long, value_name = "SECS", default_value = "60", value_parser = seconds)]
    pub idle_timeout: Duration,
    /// Seconds a room may go with nobody in it before it is closed and its
    /// files removed (with --class; 43200: twelve hours).
    #[arg(long, value_name = "SECS", default_value = "43200", value_parser = seconds)]
    pub room_expiry: Duration,
}

impl ServeArgs {
    /// The class's bounds as the options set them.
    #[must_use]
    pub fn bounds(&self) -> crate::class::Bounds {
        crate::class::Bounds {
            max_rooms: self.max_rooms as usize,
            max_clients: self.max_room_clients as usize,
            max_sockets: self.max_sockets as usize,
            idle: self.idle_timeout,
            room_expiry: self.room_expiry,
            ..crate::class::Bounds::default()
        }
    }

    /// The server's limits as the options set them.
    #[must_use]
    pub fn limits(&self) -> crate::serve::Limits {
        crate::serve::Limits {
            max_connections: self.max_connections,
            header_timeout: self.header_timeout,
            stall_timeout: self.stall_timeout,
            ..crate::serve::Limits::default()
        }
    }
}

/// A duration in seconds, fractions allowed (the tests use short ones), up to a day.
fn seconds(text: &str) -> Result<Duration, SecondsError> {
    let secs: f64 = text
        .parse()
        .map_err(|_| SecondsError::NotANumber(text.to_owned()))?;
    if !(secs > 0.0 && secs <= 86_400.0) {
        return Err(SecondsError::OutOfRange(text.to_owned()));
    }
    Ok(Duration::from_secs_f64(secs))
}

/// `formica run` options.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file: .toml, .png or .bmp.
    #[arg(required_unless_present = "url")]
    pub scenario: Option<PathBuf>,
    /// Replay a share link of the web page instead (the whole URL, or what
    /// follows `#s=`; `@FILE` reads it from a file, for links longer than a
    /// command line takes).
    #[arg(long, conflicts_with = "scenario")]
    pub url: Option<String>,
    /// Steps to run (default: the scenario's `steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Seed of the random forces (default: the scenario's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Set a scenario key (dotted, as in `formica sweep --param`), e.g.
    /// `--set potential.leader.xi=2.5`; may be given again.
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "url")]
    pub set: Vec<String>,
    /// Track-log algorithm (default: the scenario's `tracking.mode`); the
    /// values are the scenario file's, taken from the core's own enum.
    #[arg(long, value_enum)]
    pub tracking: Option<TrackingMode>,
    /// Write the metrics as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a thesis-style figure of the run here (PNG).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Write the trajectory here (CSV: step,robot,x,y,heading; robot 0 is the leader).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the sensor rays in the figure.
    #[arg(long)]
    pub rays: bool,
    /// Threads each step runs on (the same bits on every count).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Write the run as an animated GIF here (real time, at most 300 frames of at most 640 px).
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Steps between GIF frames (default, and at least: the run's steps / 300).
    #[arg(long, value_name = "K")]
    pub gif_every: Option<u64>,
}

/// Runs the command line; returns the process exit code.
#[must_use]
pub fn main() -> ExitCode {
    match execute() {
        Ok(status) => ExitCode::from(status),
        Err(CliError::Usage(e)) => {
            let _ = e.print();
            ExitCode::from(CliError::Usage(e).exit_code())
        }
        Err(e) => {
            // One `error:` line: a message's own line breaks become spaces;
            // any other control character (from a name, a key, a path in
            // it) is shown escaped.
            eprintln!("error: {}", escape(&e.to_string().replace('\n', " ")));
            ExitCode::from(e.exit_code())
        }
    }
}

/// Parses the command line and runs its command, printing its report;
/// returns the exit status of a command that finished.
///
/// # Errors
/// The command's own, or the command line's.
pub fn execute() -> Result<u8, CliError> {
    match Cli::try_parse()?.command {
        Command::Run(args) => print!("{}", escape_but_newlines(&run(&args)?)),
        Command::Serve(args) if args.class => crate::serve::serve_class(
            &args.dir,
            &args.address,
            args.limits(),
            args.bounds(),
            args.rooms.clone(),
        )?,
        Command::Serve(args) => crate::serve::serve(&args.dir, &args.address, args.limits())?,
        Command::Bench(args) => print!("{}", escape_but_newlines(&bench(&args)?)),
        Command::Sweep(args) => {
            // The table may be on standard output: the outcome goes to stderr.
            let outcome = crate::sweep::command(&args)?;
            eprintln!("{}", escape(&outcome.message));
            return Ok(outcome.status.exit_code());
        }
        Command::Arena(args) => {
            let outcome = crate::arena::command(&args)?;
            eprintln!("{}", escape(&outcome.message));
            return Ok(outcome.status.exit_code());
        }
        Command::ClassLoad(args) => {
            let report = crate::class::load::class_load(&args)?;
            println!(
                "{}",
                serde_json::to_string_pretty(&report).unwrap_or_default()
            );
        }
        Command::Lesson(args) => {
            let said = match (&args.action, &args.lesson, &args.html) {
                (Some(action), _, _) => crate::lesson::command(action).map_err(CliError::Lesson)?,
                (None, Some(lesson), Some(html)) => {
                    crate::offline::command(lesson, html, &args.web)?
                }
                // clap asks for ID and --html when there is no subcommand.
                _ => {
                    return Err(CliError::Usage(clap::Error::new(
                        clap::error::ErrorKind::MissingRequiredArgument,
                    )))
                }
            };
            print!("{}", escape_but_newlines(&said));
        }
    }
    Ok(0)
}

/// `formica run`'s outputs, each with its flag.
fn run_outputs(args: &RunArgs) -> Vec<(&'static str, &Path)> {
    [
        ("--json", &args.json),
        ("--csv", &args.csv),
        ("--png", &args.png),
        ("--gif", &args.gif),
    ]
    .into_iter()
    .filter_map(|(flag, path)| path.as_deref().map(|p| (flag, p)))
    .collect()
}

/// Runs `formica bench`, writes its JSON if asked, and returns the human summary.
///
/// # Errors
/// A [`BenchError`] naming what is wrong.
/// With one thread count the JSON is its report; with several, the list of
/// them in the order asked, and the summary says each count's speed-up over
/// the first.
pub fn bench(args: &crate::bench::BenchArgs) -> Result<String, BenchError> {
    let reports = crate::bench::bench(args)?;
    if let Some(path) = &args.json {
        let json = match reports.as_slice() {
            [one] => serde_json::to_string_pretty(one)?,
            all => serde_json::to_string_pretty(all)?,
        };
        crate::output::write(path, json.as_bytes())?;
    }
    let mut out: String = reports
        .iter()
        .map(crate::bench::BenchReport::summary)
        .collect();
    if let [first, rest @ ..] = reports.as_slice() {
        for r in rest {
            let same = if r.trajectory_hash == first.trajectory_hash {
                "the same trajectory hash"
            } else {
                "ANOTHER trajectory hash"
            };
            let _ = writeln!(
                out,
                "{} threads: {:.2} × the steps/s of {}, {same}",
                r.threads,
                r.steps_per_s / first.steps_per_s,
                first.threads
            );
        }
    }
    Ok(out)
}

/// Runs `formica run` and returns the human summary.
///
/// # Errors
/// A [`RunError`] naming the file or flag and what is wrong.
pub fn run(args: &RunArgs) -> Result<String, RunError> {
    match args.threads {
        0 => Err(RunError::NoThreads),
        1 => run_on(args, false),
        threads => rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| RunError::Pool {
                threads,
                why: e.to_string(),
            })?
            .install(|| run_on(args, true)),
    }
}

/// [`run`], its steps on the threads of the pool it is called in when `parallel`.
fn run_on(args: &RunArgs, parallel: bool) -> Result<String, RunError> {
    let overrides = |config: &mut formica_core::config::Config| {
        if let Some(seed) = args.seed {
            config.seed = seed;
        }
        if let Some(mode) = args.tracking {
            config.tracking.mode = mode;
        }
    };
    if let Some(steps) = args.steps {
        Limit::Steps.check(steps).map_err(RunError::Steps)?;
    }
    let record = args.png.is_some() || args.csv.is_some();
    if let Some(url) = &args.url {
        let file = url.strip_prefix('@').map(Path::new);
        crate::output::refuse_clashes(file.as_slice(), &run_outputs(args))?;
        let text = link_text(url)?;
        let mut shared = formica_core::share::decode(&text).map_err(RunError::Link)?;
        overrides(&mut shared.config);
        let steps = args.steps.unwrap_or(shared.steps);
        let mut session = Session::from_shared(shared).map_err(RunError::Replay)?;
        session.set_parallel(parallel);
        let outcome = run_and_animate(args, &mut session, steps, record)?;
        law_failure(session.sim())?;
        let mut summary = report(args, &outcome, session.sim())?;
        summary.push_str(&link_verdict(
            &text,
            &outcome.metrics.trajectory_hash,
            session.world_hash(),
            args.steps.is_some(),
        ));
        return Ok(summary);
    }
    let Some(path) = &args.scenario else {
        return Err(RunError::NoScenario);
    };
    let mut scenario = Scenario::load(path)?;
    crate::output::refuse_clashes(&[&scenario.path, &scenario.bitmap_path], &run_outputs(args))?;
    if !args.set.is_empty() {
        scenario = with_settings(scenario, &args.set)?;
    }
    overrides(&mut scenario.config);
    let mut sim = scenario.simulation()?;
    sim.set_parallel(parallel);
    let steps = args.steps.unwrap_or(u64::from(scenario.config.steps));
    let outcome = run_and_animate(args, &mut sim, steps, record)?;
    law_failure(&sim)?;
    report(args, &outcome, &sim)
}

/// A run whose control law failed is an error, not a report: the law is the
/// user's, and the failure is theirs to fix.
fn law_failure(sim: &formica_core::sim::Simulation) -> Result<(), RunError> {
    match sim.halted() {
        Some(why @ formica_core::state::Halt::Law { .. }) => Err(RunError::Law {
            step: sim.step_count(),
            why: why.to_string(),
        }),
        _ => Ok(()),
    }
}

/// `scenario` with every `--set KEY=VALUE` applied, its world rebuilt from
/// the bitmap under the new parameters (as `formica sweep` builds each point).
fn with_settings(scenario: Scenario, set: &[String]) -> Result<Scenario, RunError> {
    let base = crate::settings::parameters(&scenario.config)?;
    let mut keys = Vec::with_capacity(set.len());
    for text in set {
        let quote = |fault| RunError::Set {
            text: text.clone(),
            fault,
        };
        let (name, value) = crate::settings::split_assignment(text).map_err(quote)?;
        let key = crate::settings::Key::resolve(&base, name).map_err(quote)?;
        let value = key.parse(value).map_err(quote)?;
        keys.push((key, value));
    }
    let pairs: Vec<_> = keys.iter().map(|(k, v)| (k, v)).collect();
    let mut config = crate::settings::configure(&base, &pairs)?;
    formica_core::scenario::read_script(&mut config, &scenario.path)?;
    let world = formica_core::scenario::load_world(&scenario.bitmap_path, &config)?;
    Ok(Scenario {
        config,
        world,
        ..scenario
    })
}

/// The world hash after a `--url` replay, and — when the link carries the
/// page's hashes (`&h=` trajectory, `&w=` world) and the replay ran the
/// steps it recorded — whether the replay came out as the link says, in the
/// page's words.
fn link_verdict(link: &str, trajectory: &str, world: u64, other_steps: bool) -> String {
    let world = format!("{world:016x}");
    let mut out = format!("  world hash {world}\n");
    let fragment = link.rsplit_once('#').map_or("", |(_, f)| f);
    let field = |name: &str| {
        fragment
            .split('&')
            .find_map(|kv| kv.strip_prefix(name)?.strip_prefix('='))
            .filter(|v| v.len() == 16 && v.bytes().all(|b| b.is_ascii_hexdigit()))
    };
    let Some(h) = field("h") else {
        return out;
    };
    if other_steps {
        out.push_str("  the link's hashes are for the steps it recorded; --steps ran others\n");
        return out;
    }
    let says = |what: &str, mine: &str, theirs: &str| {
        if mine == theirs {
            format!("the {what} hash matches the link's")
        } else {
            format!("the {what} hash differs from the link's {theirs}")
        }
    };
    let line = match field("w") {
        Some(w) if h == trajectory && w == world => "both match the link's".to_owned(),
        Some(w) => format!(
            "{}, and {}",
            says("trajectory", trajectory, h),
            says("world", &world, w)
        ),
        None => format!(
            "{}; the link carries no world hash",
            says("trajectory", trajectory, h)
        ),
    };
    format!("{out}  link check: {line}\n")
}

/// The link text of `--url`: itself, or the contents of the file it names
/// after `@` — read no further than one byte over the link limit, so a huge
/// file is refused without being read whole.
fn link_text(url: &str) -> Result<String, RunError> {
    let Some(path) = url.strip_prefix('@') else {
        return Ok(url.to_owned());
    };
    let unread = |source| RunError::LinkFile {
        url: url.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(unread)?;
    let mut bytes = Vec::new();
    let most = formica_core::limits::MAX_LINK_BYTES as u64 + 1;
    std::io::Read::read_to_end(&mut std::io::Read::take(file, most), &mut bytes).map_err(unread)?;
    Limit::LinkBytes
        .check_count(bytes.len())
        .map_err(|source| RunError::LinkSize {
            url: url.to_owned(),
            source,
        })?;
    String::from_utf8(bytes).map_err(|_| RunError::LinkNotText {
        url: url.to_owned(),
    })
}

/// Runs the steps, writing the GIF as they go when `--gif` asks for one.
fn run_and_animate<S: runner::Stepper>(
    args: &RunArgs,
    stepper: &mut S,
    steps: u64,
    record: bool,
) -> Result<runner::RunOutcome, RunError>
where
    S::Error: Into<RunError>,
{
    let Some(path) = &args.gif else {
        return runner::try_run(stepper, steps, record).map_err(Into::into);
    };
    let at = |source| RunError::Gif {
        path: path.clone(),
        source,
    };
    let whole = crate::output::Output::create(path)?;
    let every = crate::gif::frame_interval(steps, args.gif_every);
    let mut gif = crate::gif::GifWriter::new(
        std::io::BufWriter::new(whole.handle()?),
        stepper.simulation(),
        every,
    )
    .map_err(at)?;
    let outcome = runner::run_observed(stepper, steps, record, &mut |sim| gif.observe(sim))
        .map_err(|e| match e {
            runner::RunError::Step(e) => e.into(),
            runner::RunError::Observe(e) => at(e),
        })?;
    gif.finish().map_err(at)?;
    whole.commit()?;
    Ok(outcome)
}

/// Writes the files asked for and returns the summary.
fn report(
    args: &RunArgs,
    outcome: &runner::RunOutcome,
    sim: &formica_core::sim::Simulation,
) -> Result<String, RunError> {
    let m = &outcome.metrics;
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(m)?;
        crate::output::write(path, format!("{text}\n").as_bytes())?;
    }
    if let Some(path) = &args.csv {
        crate::output::write(
            path,
            crate::csv::trajectory_csv(&outcome.trajectory).as_bytes(),
        )?;
    }
    if let Some(path) = &args.png {
        let img = figure::render(sim, &outcome.trajectory, FigureOptions { rays: args.rays });
        let png = formica_core::scenario::encode_png(img.width(), img.height(), img.into_raw())
            .map_err(|source| RunError::Png {
                path: path.clone(),
                source,
            })?;
        crate::output::write(path, &png)?;
    }
    let opt = |x: Option<f64>| x.map_or_else(|| "n/a".into(), |v| format!("{v:.3} m"));
    let goal = m.reached_goal.map_or_else(String::new, |n| {
        format!("; {n}/{} robots in the goal", m.robots)
    });
    let trap = m
        .trap_entries
        .map_or_else(String::new, |n| format!("; {n} entries into the trap"));
    let faults = if m.faults == 0 {
        String::new()
    } else {
        format!("; {} faults (non-finite states put back at rest)", m.faults)
    };
    let faults = match &m.halted {
        Some(why) => format!("{faults}\n  stopped early: {why}"),
        None => faults,
    };
    Ok(format!(
        "{}: {} robots, {} steps ({:.1} s){goal}{faults}\n  collisions: {} robot pairs, {} robots with obstacles; min separation {}, min obstacle clearance {}\n  tracking: {} blind returns to the leader ({} without repulsion){trap}\n  final energy {:.6}; tracking at end {}; trajectory hash {}\n",
        escape(&m.scenario),
        m.robots,
        m.steps,
        m.time_s,
        m.robot_collisions,
        m.obstacle_collisions,
        opt(m.min_separation_m),
        opt(m.min_obstacle_clearance_m),
        m.blind_returns_to_leader,
        m.blind_returns_without_repulsion,
        m.final_energy,
        m.tracking_at_end,
        m.trajectory_hash,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serve_options_default_to_the_servers_limits() {
        let cli = Cli::try_parse_from(["formica", "serve"]).expect("parses");
        let Command::Serve(args) = cli.command else {
            panic!("serve parses as serve");
        };
        assert_eq!(args.limits(), crate::serve::Limits::default());
        assert_eq!(args.dir, PathBuf::from("web"));
    }

    #[test]
    fn every_tracking_mode_of_the_core_is_a_tracking_value_under_its_scenario_name() {
        use clap::ValueEnum;
        let modes = TrackingMode::value_variants();
        assert!(modes.len() >= 5, "off, v1, v2, v3 and navigation at least");
        for &mode in modes {
            let name = serde_json::to_value(mode)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default();
            let cli = Cli::try_parse_from(["formica", "run", "s.toml", "--tracking", &name])
                .unwrap_or_else(|e| panic!("--tracking {name}: {e}"));
            let Command::Run(args) = cli.command else {
                panic!("run parses as run");
            };
            assert_eq!(args.tracking, Some(mode), "--tracking {name}");
        }
        let e = Cli::try_parse_from(["formica", "run", "s.toml", "--tracking", "v9"])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("navigation"), "the values are listed: {e}");
    }

    #[test]
    fn every_command_error_exits_with_status_2() {
        let run: CliError = RunError::NoScenario.into();
        let sweep: CliError = SweepError::NoTables.into();
        let arena: CliError = ArenaError::NoScenario.into();
        let bench: CliError = BenchError::NoSteps.into();
        let serve: CliError = ServeError::Runtime(std::io::Error::other("x")).into();
        for e in [run, sweep, arena, bench, serve] {
            assert_eq!(e.exit_code(), 2, "{e}");
        }
        let usage = Cli::try_parse_from(["formica", "walk"])
            .err()
            .map(CliError::from);
        assert_eq!(usage.map(|e| e.exit_code()), Some(2));
        let help = Cli::try_parse_from(["formica", "--help"])
            .err()
            .map(CliError::from);
        assert_eq!(help.map(|e| e.exit_code()), Some(0));
    }

    #[test]
    fn timeouts_take_positive_seconds() {
        assert_eq!(seconds("0.25"), Ok(Duration::from_millis(250)));
        assert_eq!(seconds("10"), Ok(Duration::from_secs(10)));
        assert_eq!(
            seconds("ten").map_err(|e| e.to_string()),
            Err("ten: not a number of seconds".to_owned())
        );
        for bad in ["0", "-1", "NaN", "inf", "1e9", "ten", ""] {
            assert!(seconds(bad).is_err(), "{bad:?}");
        }
    }
}
