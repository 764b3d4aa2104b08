//! The command line's grammar (clap's derive API): every subcommand, flag, default and help text,
//! and the checks a value needs before any scene is read (is it a whole number, is it `X,Y`).
//! Range checks against the scene rules (`max_depth` ≤ 64, the camera's size, the offset names)
//! are the library's, applied with the scene's own settings.
//!
//! Usage errors are clap's (`error: …`, the usage line, `--help`, exit code 2). The messages the
//! hand-written parser printed before clap (`unknown flag '--bogus'`, `render needs -o`, …) are
//! kept, as clap's message for a bad value and as a `tip:` line otherwise, so scripts that look
//! for them keep working.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Arg, Args, Command, Parser, Subcommand, ValueEnum};
use std::ffi::OsStr;

/// `raytree --version`: the crate version and the precision this binary traces in.
pub const VERSION: &str = if cfg!(feature = "f64") {
    concat!(env!("CARGO_PKG_VERSION"), " (f64)")
} else {
    concat!(env!("CARGO_PKG_VERSION"), " (f32)")
};

const EXIT_CODES: &str = "\
Exit status:
  0  success
  1  a bad scene (its errors on stderr, each with its JSON path and line), a flag value the scene
     rules reject (e.g. --max-depth 100), a pixel outside the image, or an I/O failure
  2  a usage error: unknown command or flag, missing argument, malformed value

Scene format: docs/scene-format.md; the ray tree JSON: docs/ray-tree.md.";

#[derive(Parser, Debug)]
#[command(
    name = "raytree",
    version = VERSION,
    about = "Ray Tree Lab's recursive (Whitted-style) ray tracer: stills, ray trees, scene checks, benchmarks",
    after_help = EXIT_CODES,
    args_override_self = true,
    arg_required_else_help = false,
    subcommand_required = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Cmd,
}

#[derive(Subcommand, Debug)]
pub enum Cmd {
    /// Render a scene to an RGBA PNG (the pixels the web app shows)
    Render(RenderArgs),
    /// Print one pixel's ray tree (JSON, or an indented listing with --format text)
    Tree(TreeArgs),
    /// Check a scene: print "ok: N objects, M lights" or its errors (exit code 1)
    ///
    /// Errors and warnings go to stderr, each with its JSON path and line.
    Validate(ValidateArgs),
    /// Write the scene in POV-Ray 3.7's scene language (for the speed comparison)
    ExportPov(ExportPovArgs),
    /// Write a mesh scene's triangles, its primary rays (and one mirror bounce) and this
    /// tracer's hits, and print its closest-hit speed (for the Embree comparison)
    ///
    /// The file's layout is in src/bin/raytree/export_rays.rs; bench/embree-bench.c reads it.
    ExportRays(ExportRaysArgs),
    /// Write a procedural benchmark scene (spheres, icosphere or torus meshes)
    Generate(GenerateArgs),
    /// Time scenes over a grid of settings against a reference image; mark the Pareto front
    ///
    /// The grid: max_depth 0 … N × min_contribution 0, 1/1024, 1/256, 1/64, 1/16 × offset robust,
    /// fixed, none, plus the reference's own setting. The reference: max_depth 32,
    /// min_contribution 0, robust, rendered by --with-f64's build, or given by --reference-png,
    /// or else by this build.
    Bench(BenchArgs),
}

/// The flags that override the scene's camera size and render settings; shared by `render`,
/// `tree`, `validate` and `export-pov`. They are validated with the scene's own settings (exit
/// code 1 when out of range).
#[derive(Args, Debug)]
#[command(next_help_heading = "Scene overrides (validated like the scene's own fields)")]
pub struct Overrides {
    /// Image width, instead of the scene's camera.width (1 … 4096)
    #[arg(long, value_name = "W", value_parser = Checked(whole), allow_hyphen_values = true)]
    pub width: Option<u64>,
    /// Image height, instead of the scene's camera.height (1 … 4096)
    #[arg(long, value_name = "H", value_parser = Checked(whole), allow_hyphen_values = true)]
    pub height: Option<u64>,
    /// Depth of the deepest ray cast, primary = 0 (0 … 64) [default: render.max_depth, 5]
    #[arg(long, value_name = "N", value_parser = Checked(whole), allow_hyphen_values = true)]
    pub max_depth: Option<u64>,
    /// Skip a child ray whose largest weight channel is below X (0 … 1) [default:
    /// render.min_contribution, 0.004]
    #[arg(long, value_name = "X", value_parser = Checked(finite), allow_hyphen_values = true)]
    pub min_contribution: Option<f64>,
    /// The fixed offset's length in scene units (0 … 1e6) [default: render.epsilon, 0.0001]
    #[arg(long, value_name = "E", value_parser = Checked(finite), allow_hyphen_values = true)]
    pub epsilon: Option<f64>,
    /// How a secondary ray's origin leaves the surface [default: render.offset, robust]
    #[arg(long, value_name = "robust|fixed|none", allow_hyphen_values = true)]
    pub offset: Option<String>,
}

impl Overrides {
    /// The render-setting flags given, as the JSON override set of `options::apply_overrides`.
    pub fn overrides(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        if let Some(d) = self.max_depth {
            m.insert("max_depth".into(), d.into());
        }
        if let Some(x) = self.min_contribution {
            m.insert("min_contribution".into(), x.into());
        }
        if let Some(x) = self.epsilon {
            m.insert("epsilon".into(), x.into());
        }
        if let Some(o) = &self.offset {
            m.insert("offset".into(), o.clone().into());
        }
        serde_json::Value::Object(m)
    }
}

/// A scene file argument's help.
const SCENE_HELP: &str = "The scene file (docs/scene-format.md)";

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[arg(value_name = "SCENE.json", help = SCENE_HELP)]
    pub scene: String,
    /// The PNG to write
    #[arg(
        short = 'o',
        long,
        value_name = "OUT.png",
        required = true,
        allow_hyphen_values = true
    )]
    pub output: String,
    /// Threads to render on (1 … 256) [default: every core]
    #[arg(long, value_name = "N", value_parser = Checked(threads), allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Print one JSON line: size, rays by kind, seconds, Mrays/s, threads, precision, offset,
    /// acceleration structure
    #[arg(long)]
    pub stats: bool,
    /// Write a map of what the recursion did at every pixel instead of the image: rays cast,
    /// deepest depth, tree nodes, the stop reason, blocked shadow rays or self-intersections
    /// (docs/aov.md)
    #[arg(long, value_name = "MAP", value_parser = PossibleValuesParser::new(AOV_MAPS))]
    pub aov: Option<String>,
    /// Write every pixel's statistics, the totals and histograms as JSON (docs/aov.md)
    #[arg(long, value_name = "PATH", allow_hyphen_values = true)]
    pub aov_json: Option<String>,
    #[command(flatten)]
    pub overrides: Overrides,
}

/// The maps `--aov` writes (`raytree::pixel_stats::AovMap` names).
pub const AOV_MAPS: [&str; 6] = ["rays", "depth", "nodes", "stop", "shadow", "selfhit"];

#[derive(Args, Debug)]
pub struct TreeArgs {
    #[arg(value_name = "SCENE.json", help = SCENE_HELP)]
    pub scene: String,
    /// The pixel, X,Y from the top-left corner (0,0)
    #[arg(long, value_name = "X,Y", required = true, value_parser = Checked(pixel), allow_hyphen_values = true)]
    pub pixel: (u32, u32),
    /// json: the tree as docs/ray-tree.md describes it; text: one line per ray, indented by the
    /// tree, for reading in a terminal
    #[arg(long, value_enum, value_name = "FORMAT", default_value_t = TreeFormat::Json)]
    pub format: TreeFormat,
    #[command(flatten)]
    pub overrides: Overrides,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TreeFormat {
    Json,
    Text,
}

#[derive(Args, Debug)]
pub struct ValidateArgs {
    #[arg(value_name = "SCENE.json", help = SCENE_HELP)]
    pub scene: String,
    #[command(flatten)]
    pub overrides: Overrides,
}

#[derive(Args, Debug)]
pub struct ExportPovArgs {
    #[arg(value_name = "SCENE.json", help = SCENE_HELP)]
    pub scene: String,
    /// The POV-Ray scene to write (max_trace_level = max_depth + 1, adc_bailout =
    /// min_contribution)
    #[arg(
        short = 'o',
        long,
        value_name = "SCENE.pov",
        required = true,
        allow_hyphen_values = true
    )]
    pub output: String,
    #[command(flatten)]
    pub overrides: Overrides,
}

#[derive(Args, Debug)]
pub struct ExportRaysArgs {
    #[arg(value_name = "SCENE.json", help = SCENE_HELP)]
    pub scene: String,
    /// The ray file to write
    #[arg(
        short = 'o',
        long,
        value_name = "RAYS.bin",
        required = true,
        allow_hyphen_values = true
    )]
    pub output: String,
    /// Add one mirror bounce of every primary ray that hits
    #[arg(long)]
    pub bounce: bool,
    /// Timing rounds of the closest-hit queries, the best one reported
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub rounds: u32,
    #[command(flatten)]
    pub overrides: Overrides,
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// The scene to build
    #[arg(value_name = "KIND", required = true, value_parser = kinds())]
    pub kind: String,
    /// spheres: the sphere count [default: 1000]; icosphere: subdivisions, at most 8 [default: 6];
    /// torus: segments around the ring, 3 … 4000 [default: 400]
    #[arg(long, value_name = "N", value_parser = Checked(whole_u32), allow_hyphen_values = true)]
    pub size: Option<u32>,
    /// The scene file to write
    #[arg(
        short = 'o',
        long,
        value_name = "SCENE.json",
        required = true,
        allow_hyphen_values = true
    )]
    pub output: String,
}

fn kinds() -> PossibleValuesParser {
    PossibleValuesParser::new(crate::generate::KINDS.split(", "))
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// The scenes to time (one table, or one block of JSON lines, per scene)
    #[arg(value_name = "SCENE.json", required = true)]
    pub scenes: Vec<String>,
    /// Scale each scene so its longer side is at most MAX_SIDE pixels (8 … 4096)
    #[arg(long = "size", value_name = "MAX_SIDE", default_value_t = 192, value_parser = Checked(bench_size), allow_hyphen_values = true)]
    pub max_side: u32,
    /// Renders per setting; the median time is reported (1 … 100)
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = Checked(bench_runs), allow_hyphen_values = true)]
    pub runs: usize,
    /// Threads per render (1 … 256)
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = Checked(bench_threads), allow_hyphen_values = true)]
    pub threads: usize,
    /// The grid's deepest max_depth: the grid runs 0 … N (0 … 64)
    #[arg(long, value_name = "N", default_value_t = 8, value_parser = Checked(bench_depth), allow_hyphen_values = true)]
    pub max_depth: u32,
    /// A raytree built with --features f64: renders the reference (max_depth 32, min_contribution
    /// 0) and adds its own f64 rows [default: the reference is this build's own]
    #[arg(long, value_name = "PATH_TO_F64_RAYTREE", allow_hyphen_values = true)]
    pub with_f64: Option<String>,
    /// Measure against this RGBA PNG instead of rendering a reference
    #[arg(long, value_name = "PNG", allow_hyphen_values = true)]
    pub reference_png: Option<String>,
    /// Print one JSON object per row instead of the table
    #[arg(long)]
    pub json: bool,
}

impl BenchArgs {
    pub fn into_bench(self) -> crate::bench::BenchArgs {
        crate::bench::BenchArgs {
            scenes: self.scenes,
            max_side: self.max_side,
            runs: self.runs,
            threads: self.threads,
            max_depth: self.max_depth,
            with_f64: self.with_f64,
            reference_png: self.reference_png,
            json: self.json,
        }
    }
}

// ---------------------------------------------------------------------------- value checks

/// A value parser from a `fn(flag, value)`: its error is the message given, in clap's format.
#[derive(Clone, Copy)]
struct Checked<T>(fn(&str, &str) -> Result<T, String>);

impl<T: Clone + Send + Sync + 'static> TypedValueParser for Checked<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &Command, arg: Option<&Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let flag = arg
            .and_then(Arg::get_long)
            .map_or(String::new(), |l| format!("--{l}"));
        (self.0)(&flag, &value.to_string_lossy())
            .map_err(|m| clap::Error::raw(ErrorKind::ValueValidation, m).format(&mut cmd.clone()))
    }
}

fn whole(flag: &str, v: &str) -> Result<u64, String> {
    v.parse::<u64>()
        .map_err(|_| format!("{flag}: '{v}' is not a whole number"))
}

fn whole_u32(flag: &str, v: &str) -> Result<u32, String> {
    v.parse::<u32>()
        .map_err(|_| format!("{flag}: '{v}' is not a whole number"))
}

fn finite(flag: &str, v: &str) -> Result<f64, String> {
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or(format!("{flag}: '{v}' is not a finite number"))
}

fn threads(flag: &str, v: &str) -> Result<usize, String> {
    let n = whole(flag, v)?;
    if n == 0 || n > 256 {
        return Err(format!("{flag}: must be from 1 to 256"));
    }
    Ok(n as usize)
}

fn pixel(flag: &str, v: &str) -> Result<(u32, u32), String> {
    let (x, y) = v
        .split_once(',')
        .ok_or(format!("{flag}: '{v}' is not X,Y"))?;
    let x = x
        .trim()
        .parse()
        .map_err(|_| format!("{flag}: bad X in '{v}'"))?;
    let y = y
        .trim()
        .parse()
        .map_err(|_| format!("{flag}: bad Y in '{v}'"))?;
    Ok((x, y))
}

/// `raytree bench`'s limits: a whole number from `lo` to `hi`.
fn ranged(flag: &str, v: &str, lo: u64, hi: u64) -> Result<u64, String> {
    v.parse::<u64>()
        .ok()
        .filter(|n| (lo..=hi).contains(n))
        .ok_or(format!(
            "{flag}: '{v}' must be a whole number from {lo} to {hi}"
        ))
}

fn bench_size(flag: &str, v: &str) -> Result<u32, String> {
    ranged(flag, v, 8, 4096).map(|n| n as u32)
}

fn bench_runs(flag: &str, v: &str) -> Result<usize, String> {
    ranged(flag, v, 1, 100).map(|n| n as usize)
}

fn bench_threads(flag: &str, v: &str) -> Result<usize, String> {
    ranged(flag, v, 1, 256).map(|n| n as usize)
}

fn bench_depth(flag: &str, v: &str) -> Result<u32, String> {
    ranged(flag, v, 0, 64).map(|n| n as u32)
}

// ---------------------------------------------------------------------------- errors

/// Parses the command line; on a usage error adds the hand-written parser's message as a `tip:`
/// line (see the module comment). `--help` and `--version` come back as errors too (clap prints
/// them to stdout with exit code 0).
pub fn parse(argv: &[String]) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(std::iter::once("raytree".to_string()).chain(argv.iter().cloned())).map_err(
        |mut e| {
            let tips = legacy_messages(&e, argv);
            if !tips.is_empty() {
                let mut all = match e.get(ContextKind::Suggested) {
                    Some(ContextValue::StyledStrs(s)) => s.clone(),
                    _ => Vec::new(),
                };
                all.extend(tips.into_iter().map(Into::into));
                e.insert(ContextKind::Suggested, ContextValue::StyledStrs(all));
            }
            e
        },
    )
}

/// The messages the hand-written parser gave for this usage error.
fn legacy_messages(e: &clap::Error, argv: &[String]) -> Vec<String> {
    let command = argv.first().map_or("", String::as_str);
    let strings = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => vec![s.clone()],
        Some(ContextValue::Strings(s)) => s.clone(),
        _ => Vec::new(),
    };
    match e.kind() {
        ErrorKind::UnknownArgument => strings(ContextKind::InvalidArg)
            .into_iter()
            .filter(|a| a.starts_with('-'))
            .map(|a| format!("unknown flag '{a}'"))
            .collect(),
        ErrorKind::InvalidSubcommand => strings(ContextKind::InvalidSubcommand)
            .into_iter()
            .map(|c| format!("unknown command '{c}'"))
            .collect(),
        ErrorKind::MissingSubcommand => vec!["missing command".into()],
        ErrorKind::MissingRequiredArgument => strings(ContextKind::InvalidArg)
            .into_iter()
            .filter_map(|a| missing_message(command, &a))
            .collect(),
        // A flag at the end of the line without its value (any later word would be its value).
        ErrorKind::InvalidValue if matches!(e.get(ContextKind::InvalidValue), Some(ContextValue::String(v)) if v.is_empty()) => {
            argv.last()
                .filter(|a| a.starts_with('-'))
                .map(|a| vec![format!("{a} needs a value")])
                .unwrap_or_default()
        }
        ErrorKind::InvalidValue if command == "generate" => strings(ContextKind::InvalidValue)
            .into_iter()
            .map(|k| {
                format!(
                    "unknown scene kind '{k}' (known: {})",
                    crate::generate::KINDS
                )
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// `arg` is clap's name of a missing argument, e.g. `--output <OUT.png>` or `<SCENE.json>`.
fn missing_message(command: &str, arg: &str) -> Option<String> {
    let flag = arg.split(' ').next().unwrap_or(arg);
    Some(match (command, flag) {
        ("bench", _) => "bench needs at least one SCENE.json".into(),
        ("generate", "<KIND>") => format!("generate needs a kind ({})", crate::generate::KINDS),
        (_, "--output") => format!("{command} needs -o {}", value_name(arg)),
        (_, "--pixel") => format!("{command} needs --pixel X,Y"),
        (_, "<SCENE.json>") => "missing SCENE.json".into(),
        _ => return None,
    })
}

/// `--output <OUT.png>` → `OUT.png`.
fn value_name(arg: &str) -> &str {
    arg.split_once('<')
        .map_or(arg, |(_, v)| v.trim_end_matches('>'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grammar_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
