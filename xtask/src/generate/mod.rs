//! `cargo xtask generate`: families of problem files, deterministic from a seed.
//!
//! `--family office|layers --count N --seed S --out DIR` writes `DIR/FAMILY-0001.toml` …
//! `DIR/FAMILY-NNNN.toml`; problem `i` (from 1) is drawn from seed `S + i − 1` alone, so one
//! problem of a run can be made again with `--count 1 --seed S+i−1`. Every problem is loaded
//! with [`stamp_core::Problem::from_toml_str`] before anything is written. Each file starts with
//! a header of `#` lines ([`output::header`]); a file in the way that lacks it is never
//! overwritten. The construction rules of the families are in `docs/generate.md`.

mod arms;
mod geometry;
mod layers;
mod office;
mod output;
mod rng;
mod spec;

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use rayon::prelude::*;

use self::layers::LayersOptions;
use self::office::OfficeOptions;
use self::output::HeaderInfo;
use self::rng::Draw;
use self::spec::Generated;

/// The problem families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Family {
    /// Rooms off a hall, doors, furniture; a dark short route and bright detours.
    Office,
    /// Layered task graphs of depth × width, all-to-all between layers, dark discs.
    Layers,
}

impl Family {
    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Family::Office => "office",
            Family::Layers => "layers",
        }
    }

    /// The random stream of the family, so that two families never share draws.
    fn stream(self) -> u64 {
        match self {
            Family::Office => 1,
            Family::Layers => 2,
        }
    }
}

/// Options of `cargo xtask generate`.
#[derive(Debug, Clone, Args)]
pub struct GenerateArgs {
    /// The family: office or layers.
    #[arg(long, value_enum)]
    pub family: Family,
    /// How many problems (1–9999).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=9999))]
    pub count: u32,
    /// Seed of the first problem; problem i (from 1) uses seed + i − 1.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory, created if absent.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// office: rooms along the north side, 2–8 [default: drawn from 2–4 per problem].
    #[arg(long)]
    pub rooms: Option<u32>,
    /// layers: number of layers, 1–500 [default: 4].
    #[arg(long)]
    pub depth: Option<u32>,
    /// layers: vertices per layer, 1–50 [default: 3].
    #[arg(long)]
    pub width: Option<u32>,
}

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// Bad options.
    #[error("{0}")]
    Usage(String),
    /// A file to be written exists and was not made by this generator.
    #[error(
        "{}: exists and does not start with this generator's header; not overwriting it \
         (move it away or choose another --out)",
        path.display()
    )]
    Foreign {
        /// The file.
        path: PathBuf,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What went wrong.
        source: io::Error,
    },
    /// A generated problem does not load: a bug of the generator.
    #[error("generated problem {} does not load: {message}", path.display())]
    Invalid {
        /// Where it would have been written.
        path: PathBuf,
        /// The loader's message.
        message: String,
    },
}

impl GenerateError {
    /// 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            GenerateError::Usage(_) | GenerateError::Foreign { .. } => 2,
            GenerateError::Io { .. } | GenerateError::Invalid { .. } => 1,
        }
    }
}

/// The family with its options resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FamilyOptions {
    Office(OfficeOptions),
    Layers(LayersOptions),
}

/// A checked request.
#[derive(Debug, Clone, PartialEq)]
struct Request {
    family: Family,
    options: FamilyOptions,
    count: u32,
    seed: u64,
    out: PathBuf,
}

/// Runs `cargo xtask generate`.
pub fn run(args: &GenerateArgs) -> Result<(), GenerateError> {
    let request = resolve(args)?;
    let files = render_all(&request)?;
    write_all(&request.out, &files)?;
    println!(
        "wrote {} {} problems to {} (seeds {}..={})",
        files.len(),
        request.family.name(),
        request.out.display(),
        request.seed,
        request.seed + u64::from(request.count) - 1
    );
    Ok(())
}

fn usage(message: impl Into<String>) -> GenerateError {
    GenerateError::Usage(message.into())
}

/// Checks the options and applies the defaults.
fn resolve(args: &GenerateArgs) -> Result<Request, GenerateError> {
    let options = match args.family {
        Family::Office => FamilyOptions::Office(office_options(args)?),
        Family::Layers => FamilyOptions::Layers(layers_options(args)?),
    };
    if args.seed.checked_add(u64::from(args.count) - 1).is_none() {
        return Err(usage(format!(
            "--seed {} + --count {} runs past the largest seed",
            args.seed, args.count
        )));
    }
    if args.out.exists() && !args.out.is_dir() {
        return Err(usage(format!(
            "--out {} exists and is not a directory",
            args.out.display()
        )));
    }
    Ok(Request {
        family: args.family,
        options,
        count: args.count,
        seed: args.seed,
        out: args.out.clone(),
    })
}

fn office_options(args: &GenerateArgs) -> Result<OfficeOptions, GenerateError> {
    if args.depth.is_some() || args.width.is_some() {
        return Err(usage("--depth and --width belong to the layers family"));
    }
    let max = office::MAX_ROOMS;
    match args.rooms {
        Some(r) if !(2..=max).contains(&r) => Err(usage(format!(
            "--rooms must be between 2 and {max}, got {r}"
        ))),
        rooms => Ok(OfficeOptions { rooms }),
    }
}

fn layers_options(args: &GenerateArgs) -> Result<LayersOptions, GenerateError> {
    if args.rooms.is_some() {
        return Err(usage("--rooms belongs to the office family"));
    }
    let depth = args.depth.unwrap_or(layers::DEFAULT_DEPTH);
    let width = args.width.unwrap_or(layers::DEFAULT_WIDTH);
    if !(1..=layers::MAX_DEPTH).contains(&depth) {
        return Err(usage(format!(
            "--depth must be between 1 and {}, got {depth}",
            layers::MAX_DEPTH
        )));
    }
    if !(1..=layers::MAX_WIDTH).contains(&width) {
        return Err(usage(format!(
            "--width must be between 1 and {}, got {width}",
            layers::MAX_WIDTH
        )));
    }
    Ok(LayersOptions { depth, width })
}

/// `FAMILY-0001.toml` for problem 1.
fn file_name(family: Family, index: u32) -> String {
    format!("{}-{index:04}.toml", family.name())
}

/// The command line that makes `count` problems from `seed`.
fn command(request: &Request, count: u32, seed: u64) -> String {
    let mut out = format!(
        "cargo xtask generate --family {} --count {count} --seed {seed} --out {}",
        request.family.name(),
        shell_word(&request.out.display().to_string())
    );
    match request.options {
        FamilyOptions::Office(OfficeOptions { rooms: Some(r) }) => {
            let _ = write!(out, " --rooms {r}");
        }
        FamilyOptions::Office(_) => {}
        FamilyOptions::Layers(LayersOptions { depth, width }) => {
            let _ = write!(out, " --depth {depth} --width {width}");
        }
    }
    out
}

/// `word` quoted for a POSIX shell when it needs it.
fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./+=:,".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Draws problem `index` (from 1) and returns its file's text.
fn render(request: &Request, index: u32) -> String {
    let seed = request.seed + u64::from(index - 1);
    let name = file_name(request.family, index);
    let name = name.trim_end_matches(".toml");
    let mut draw = Draw::new(seed, request.family.stream());
    let Generated { spec, summary } = match request.options {
        FamilyOptions::Office(o) => office::generate(&mut draw, o, name),
        FamilyOptions::Layers(o) => layers::generate(&mut draw, o, name),
    };
    let head = output::header(&HeaderInfo {
        command: &command(request, request.count, request.seed),
        alone: &command(request, 1, seed),
        family: request.family.name(),
        index,
        count: request.count,
        seed,
        summary: &summary,
    });
    head + &spec.to_toml()
}

/// Every file of the request, each checked to load, as (path, text).
fn render_all(request: &Request) -> Result<Vec<(PathBuf, String)>, GenerateError> {
    (1..=request.count)
        .into_par_iter()
        .map(|index| {
            let path = request.out.join(file_name(request.family, index));
            let text = render(request, index);
            check_loads(&path, &text)?;
            Ok((path, text))
        })
        .collect()
}

fn check_loads(path: &Path, text: &str) -> Result<(), GenerateError> {
    stamp_core::Problem::from_toml_str(text, path)
        .map(|_| ())
        .map_err(|e| GenerateError::Invalid {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Refuses before writing anything if any file in the way is foreign, then writes the files
/// atomically (all of them in full before any replaces an old one).
fn write_all(out: &Path, files: &[(PathBuf, String)]) -> Result<(), GenerateError> {
    let io_error = |path: &Path| {
        let path = path.to_path_buf();
        move |source| GenerateError::Io { path, source }
    };
    for (path, _) in files {
        if !output::is_replaceable(path).map_err(io_error(path))? {
            return Err(GenerateError::Foreign { path: path.clone() });
        }
    }
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let mut staged = crate::atomic::Staged::default();
    for (path, text) in files {
        staged
            .write(path, text.as_bytes())
            .map_err(|(path, source)| GenerateError::Io { path, source })?;
    }
    staged
        .commit()
        .map(|_| ())
        .map_err(|(path, source)| GenerateError::Io { path, source })
}

#[cfg(test)]
mod tests;
