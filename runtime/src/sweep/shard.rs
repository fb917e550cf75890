//! Sharded sweeps: one sweep split over independent processes (a batch
//! engine's array jobs, GNU parallel), each writing a shard file, and the
//! merge of those files into the [`Sweep`] the unsharded run reports.
//!
//! **Partition.** Shard `K` of `N` holds the contiguous block of run indices
//! [`shard_runs`]`(R, K, N)` = `⌊K·R/N⌋ .. ⌊(K+1)·R/N⌋` (block sizes differ
//! by at most one; with `N > R` some shards hold no run). A run's plant and
//! seeds depend only on its index, so the blocks together are the sweep.
//!
//! **Shard file** (`shard-K-of-N.json`, [`file_name`]): a JSON object
//! ([`ShardFile`]) with its kind and format version, the hydrac version,
//! the sweep's fingerprint ([`fingerprint`]: SHA-256 of the spec file's
//! bytes and of every option that changes results), `K`, `N`, `R`, the base
//! seed, the run indices it holds and the [`SweepPart`] of those runs: the
//! drawn plants and, per simulation, every number the report reads, at full
//! precision (finite numbers read back bit for bit, NaN and ±∞ as strings;
//! see `exact.rs`). It is written to a temporary file in the same directory
//! and renamed ([`write`]), so a killed job leaves no partial shard file.
//!
//! **Merge** ([`merge`]): every file must be a shard file of this format
//! version, of one hydrac version, one fingerprint, one `N` and one `R`;
//! every `K` in `0..N` must be there exactly once and the run indices must
//! cover `0..R` exactly once. Anything else is a [`ShardError`] naming the
//! file and what is wrong.

use std::collections::BTreeMap;
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};

use super::{Sweep, SweepPart, run_seed};

/// The `kind` of a shard file.
pub const SHARD_KIND: &str = "hydrac-sweep-shard";

/// The format version this hydrac writes and reads.
pub const SHARD_FORMAT_VERSION: u32 = 1;

/// The name of the partition ([`shard_runs`]) written into shard files.
pub const PARTITION: &str = "contiguous";

/// The largest shard file [`read`] reads, bytes.
pub const MAX_SHARD_BYTES: u64 = 1 << 31;

/// The run indices of shard `shard` of `shards` of a sweep of `runs` runs:
/// the contiguous block `⌊K·R/N⌋ .. ⌊(K+1)·R/N⌋` (empty for `shards == 0`).
pub fn shard_runs(runs: usize, shard: usize, shards: usize) -> Range<usize> {
    if shards == 0 {
        return 0..0;
    }
    let at = |k: usize| ((k as u128 * runs as u128) / shards as u128) as usize;
    at(shard.min(shards))..at((shard + 1).min(shards))
}

/// The file name of shard `shard` of `shards`: `shard-K-of-N.json`.
pub fn file_name(shard: usize, shards: usize) -> String {
    format!("shard-{shard}-of-{shards}.json")
}

/// The fingerprint of a sweep: SHA-256 (hex) of a domain tag, the spec
/// file's bytes and the compact JSON of `options` (every option that changes
/// the results: runs, seed, controllers, substeps, engine, latency,
/// experiments, as the caller lists them).
pub fn fingerprint(spec: &[u8], options: &Value) -> String {
    let mut h = Sha256::new();
    h.update(b"hydrac sweep fingerprint 1\0");
    h.update((spec.len() as u64).to_le_bytes());
    h.update(spec);
    h.update(options.to_string().as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// A shard file (see the [module docs](self)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// [`SHARD_KIND`].
    pub kind: String,
    /// [`SHARD_FORMAT_VERSION`].
    pub format_version: u32,
    /// The version of the hydrac that wrote it.
    pub hydrac_version: String,
    /// [`fingerprint`] of the spec and options.
    pub fingerprint: String,
    /// The spec file as given on the command line (for messages only).
    pub spec_path: String,
    /// The options the fingerprint covers, as hashed.
    pub options: Value,
    /// K, 0-based.
    pub shard: usize,
    /// N.
    pub shards: usize,
    /// R, the runs of the whole sweep.
    pub total_runs: usize,
    /// The base seed.
    pub seed: u64,
    /// [`PARTITION`].
    pub partition: String,
    /// The run indices this shard holds ([`shard_runs`]).
    pub run_indices: Vec<usize>,
    /// Which engine ran each controller (the report's `engines`).
    pub engines: Value,
    /// The same as the line the unsharded sweep prints.
    pub engines_text: String,
    /// The plants and simulations of the shard's runs.
    pub sweep: SweepPart,
}

/// Why shard files could not be written, read or merged.
#[derive(Debug, Clone, PartialEq)]
pub enum ShardError {
    /// A file or directory could not be read or written.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        error: String,
    },
    /// Not a shard file this hydrac reads (malformed JSON, another kind,
    /// another format version, a field missing or of the wrong type).
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// A shard file whose content contradicts itself.
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// A shard file of another sweep than the first file's.
    OtherSweep {
        /// The file.
        path: PathBuf,
        /// The first file.
        reference: PathBuf,
        /// What differs.
        what: String,
    },
    /// The same shard in two files.
    Twice {
        /// K.
        shard: usize,
        /// N.
        shards: usize,
        /// The first file holding it.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// Shards of `0..N` that no file holds.
    Missing {
        /// The missing K's.
        shards: Vec<usize>,
        /// N.
        of: usize,
        /// The command that computes one (the first missing).
        command: String,
    },
    /// No shard file among the arguments.
    NoFiles {
        /// The arguments.
        args: Vec<PathBuf>,
    },
}

impl std::fmt::Display for ShardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardError::Io { path, error } => write!(f, "{}: {error}", path.display()),
            ShardError::Format { path, what } => write!(
                f,
                "{}: not a shard file of `hydrac sweep --shard` (format {SHARD_FORMAT_VERSION}): \
                 {what}; rerun that shard with this hydrac",
                path.display()
            ),
            ShardError::Inconsistent { path, what } => write!(
                f,
                "{}: damaged shard file: {what}; rerun that shard",
                path.display()
            ),
            ShardError::OtherSweep {
                path,
                reference,
                what,
            } => write!(
                f,
                "{}: a shard of another sweep than {}: {what}; merge only the shards of one \
                 sweep (same spec file, hydrac and options)",
                path.display(),
                reference.display()
            ),
            ShardError::Twice {
                shard,
                shards,
                first,
                second,
            } => write!(
                f,
                "shard {shard} of {shards} twice: {} and {}; merge one of them",
                first.display(),
                second.display()
            ),
            ShardError::Missing {
                shards,
                of,
                command,
            } => {
                let list: Vec<String> = shards.iter().map(|k| k.to_string()).collect();
                write!(
                    f,
                    "missing shard{} {} of {of} ({}); compute it with `{command}` and merge again",
                    if shards.len() == 1 { "" } else { "s" },
                    list.join(", "),
                    shards
                        .iter()
                        .take(3)
                        .map(|&k| file_name(k, *of))
                        .collect::<Vec<_>>()
                        .join(", ")
                        + if shards.len() > 3 { ", …" } else { "" }
                )
            }
            ShardError::NoFiles { args } => {
                let list: Vec<String> = args.iter().map(|p| p.display().to_string()).collect();
                write!(
                    f,
                    "no shard file (shard-K-of-N.json) in {}; give the directories of \
                     `hydrac sweep --shard K/N --out DIR` or the files themselves",
                    list.join(", ")
                )
            }
        }
    }
}

impl std::error::Error for ShardError {}

fn io(path: &Path, e: impl std::fmt::Display) -> ShardError {
    ShardError::Io {
        path: path.to_path_buf(),
        error: e.to_string(),
    }
}

/// Writes `file` as `dir/shard-K-of-N.json` (creating `dir`): to a
/// temporary file in `dir` first, synced, then renamed over the name, so
/// the name only ever holds a whole file. Returns the path written.
pub fn write(dir: &Path, file: &ShardFile) -> Result<PathBuf, ShardError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let name = file_name(file.shard, file.shards);
    let path = dir.join(&name);
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let text = serde_json::to_vec_pretty(file).map_err(|e| io(&path, e))?;
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&text)?;
        f.write_all(b"\n")?;
        f.sync_all()?;
        std::fs::rename(&tmp, &path)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(&path, e));
    }
    // Make the rename itself durable where the platform allows it.
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(path)
}

/// Reads a shard file: its kind and format version first (for a clear
/// message on another version), then the whole [`ShardFile`].
pub fn read(path: &Path) -> Result<ShardFile, ShardError> {
    let text = hydrac_spec::files::read_text(path, MAX_SHARD_BYTES).map_err(|e| io(path, e))?;
    let format = |what: String| ShardError::Format {
        path: path.to_path_buf(),
        what,
    };
    let value: Value =
        serde_json::from_str(&text).map_err(|e| format(format!("not valid JSON ({e})")))?;
    if value.get("kind").and_then(Value::as_str) != Some(SHARD_KIND) {
        return Err(format(format!("no `\"kind\": \"{SHARD_KIND}\"`")));
    }
    match value.get("format_version").and_then(Value::as_u64) {
        Some(v) if v == u64::from(SHARD_FORMAT_VERSION) => {}
        Some(v) => {
            return Err(format(format!(
                "format version {v}, this hydrac reads version {SHARD_FORMAT_VERSION}"
            )));
        }
        None => return Err(format("no `format_version`".into())),
    }
    serde_json::from_value(value).map_err(|e| format(e.to_string()))
}

/// The shard files the arguments name: a directory gives its files named
/// `shard-*.json` (sorted by name), a file is taken as it is.
pub fn shard_paths(args: &[PathBuf]) -> Result<Vec<PathBuf>, ShardError> {
    let mut out = Vec::new();
    for arg in args {
        let meta = std::fs::metadata(arg).map_err(|e| io(arg, e))?;
        if meta.is_dir() {
            let mut found = Vec::new();
            for entry in std::fs::read_dir(arg).map_err(|e| io(arg, e))? {
                let entry = entry.map_err(|e| io(arg, e))?;
                let name = entry.file_name();
                let name = name.to_string_lossy();
                if name.starts_with("shard-") && name.ends_with(".json") {
                    found.push(entry.path());
                }
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(arg.clone());
        }
    }
    if out.is_empty() {
        return Err(ShardError::NoFiles {
            args: args.to_vec(),
        });
    }
    Ok(out)
}

/// The merged sweep and what its report prints besides.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The sweep of every shard's runs.
    pub sweep: Sweep,
    /// Which engine ran each controller.
    pub engines: Value,
    /// The engine line of the unsharded sweep.
    pub engines_text: String,
    /// N.
    pub shards: usize,
}

/// Reads and merges the shard files the arguments name ([`shard_paths`]),
/// after the checks of the [module docs](self).
pub fn merge(args: &[PathBuf]) -> Result<Merged, ShardError> {
    let files = shard_paths(args)?
        .into_iter()
        .map(|p| read(&p).map(|f| (p, f)))
        .collect::<Result<Vec<_>, _>>()?;
    merge_files(files)
}

/// Checks that `f` agrees with itself: K below N, its run indices the
/// partition's block, the plants and simulations those of its runs in
/// order, every simulation's experiment and joints known.
fn check_file(path: &Path, f: &ShardFile) -> Result<(), ShardError> {
    let bad = |what: String| ShardError::Inconsistent {
        path: path.to_path_buf(),
        what,
    };
    if f.partition != PARTITION {
        return Err(ShardError::Format {
            path: path.to_path_buf(),
            what: format!(
                "partition `{}`, this hydrac knows `{PARTITION}`",
                f.partition
            ),
        });
    }
    if f.shard >= f.shards {
        return Err(bad(format!("shard {} of {}", f.shard, f.shards)));
    }
    let block = shard_runs(f.total_runs, f.shard, f.shards);
    if !f.run_indices.iter().copied().eq(block.clone()) {
        return Err(bad(format!(
            "holds runs {:?}, shard {} of {} of {} runs is runs {}..{}",
            f.run_indices, f.shard, f.shards, f.total_runs, block.start, block.end
        )));
    }
    let p = &f.sweep;
    if p.seed != f.seed {
        return Err(bad(format!("seed {} and {}", f.seed, p.seed)));
    }
    if p.run_indices() != f.run_indices {
        return Err(bad(format!(
            "plants of runs {:?}, run indices {:?}",
            p.run_indices(),
            f.run_indices
        )));
    }
    if let Some(d) = p.draws.iter().find(|d| d.seed != run_seed(f.seed, d.run)) {
        return Err(bad(format!("run {} has seed {}", d.run, d.seed)));
    }
    if let Some(ex) = p
        .experiments
        .iter()
        .find(|e| e.focus >= e.joints.len().max(1))
    {
        return Err(bad(format!(
            "experiment `{}` focuses on joint {} of {}",
            ex.name,
            ex.focus,
            ex.joints.len()
        )));
    }
    let expected = f.run_indices.len() * p.experiments.len() * p.contenders.len();
    if p.runs.len() != expected {
        return Err(bad(format!(
            "{} simulations, {} runs × {} experiments × {} controllers are {expected}",
            p.runs.len(),
            f.run_indices.len(),
            p.experiments.len(),
            p.contenders.len()
        )));
    }
    let order = f.run_indices.iter().flat_map(|&k| {
        (0..p.experiments.len()).flat_map(move |e| p.contenders.iter().map(move |c| (k, e, c)))
    });
    for (r, (k, e, c)) in p.runs.iter().zip(order) {
        if (r.run, r.experiment, r.result.contender.label) != (k, e, c.label) {
            return Err(bad(format!(
                "simulation (run {}, experiment {}, {}) where (run {k}, experiment {e}, {}) \
                 belongs",
                r.run, r.experiment, r.result.contender.label, c.label
            )));
        }
        if r.seed != run_seed(f.seed, k) {
            return Err(bad(format!("run {k} has seed {}", r.seed)));
        }
        if r.result.joints.len() != p.experiments[e].joints.len() {
            return Err(bad(format!(
                "run {k} of `{}` with {}: {} joints, the experiment tracks {}",
                p.experiments[e].name,
                c.label,
                r.result.joints.len(),
                p.experiments[e].joints.len()
            )));
        }
    }
    Ok(())
}

/// The command that computes shard `k` of the sweep `f` belongs to.
fn shard_command(f: &ShardFile, k: usize) -> String {
    let o = &f.options;
    let mut cmd = format!(
        "hydrac sweep {} --runs {} --seed {}",
        f.spec_path, f.total_runs, f.seed
    );
    if let Some(cs) = o.get("controllers").and_then(Value::as_array) {
        let cs: Vec<&str> = cs.iter().filter_map(Value::as_str).collect();
        cmd.push_str(&format!(" --controllers {}", cs.join(",")));
    }
    if let Some(s) = o.get("substeps").and_then(Value::as_u64) {
        cmd.push_str(&format!(" --substeps {s}"));
    }
    if let Some(e) = o.get("engine").and_then(Value::as_str) {
        cmd.push_str(&format!(" --engine {e}"));
    }
    if let Some(l) = o.get("latency").and_then(Value::as_f64) {
        cmd.push_str(&format!(" --latency {l}"));
    }
    if let Some(es) = o.get("experiments").and_then(Value::as_array)
        && !es.is_empty()
    {
        let es: Vec<&str> = es.iter().filter_map(Value::as_str).collect();
        cmd.push_str(&format!(" --experiments {}", es.join(",")));
    }
    cmd.push_str(&format!(" --shard {k}/{} --out DIR", f.shards));
    cmd
}

/// Merges read shard files (see [`merge`]).
pub fn merge_files(files: Vec<(PathBuf, ShardFile)>) -> Result<Merged, ShardError> {
    let Some((ref_path, reference)) = files.first() else {
        return Err(ShardError::NoFiles { args: Vec::new() });
    };
    for (path, f) in &files {
        check_file(path, f)?;
        let other = |what: String| ShardError::OtherSweep {
            path: path.clone(),
            reference: ref_path.clone(),
            what,
        };
        if f.hydrac_version != reference.hydrac_version {
            return Err(other(format!(
                "written by hydrac {}, the other by {}",
                f.hydrac_version, reference.hydrac_version
            )));
        }
        if f.shards != reference.shards {
            return Err(other(format!(
                "shard {} of {}, the other of {}",
                f.shard, f.shards, reference.shards
            )));
        }
        if f.total_runs != reference.total_runs {
            return Err(other(format!(
                "a sweep of {} runs, the other of {}",
                f.total_runs, reference.total_runs
            )));
        }
        if f.fingerprint != reference.fingerprint {
            return Err(other(format!(
                "fingerprint {}…, the other {}… (another spec file or other options; this \
                 one: {}, the other: {})",
                &f.fingerprint[..f.fingerprint.len().min(12)],
                &reference.fingerprint[..reference.fingerprint.len().min(12)],
                f.options,
                reference.options
            )));
        }
        let (p, q) = (&f.sweep, &reference.sweep);
        if p.spec != q.spec
            || p.experiments != q.experiments
            || p.contenders != q.contenders
            || f.seed != reference.seed
            || f.engines != reference.engines
            || f.engines_text != reference.engines_text
        {
            return Err(other(
                "same fingerprint but another spec name, seed, experiments, controllers or \
                 engines"
                    .into(),
            ));
        }
    }
    let n = reference.shards;
    let mut by_shard: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for (path, f) in &files {
        if let Some(first) = by_shard.insert(f.shard, path) {
            return Err(ShardError::Twice {
                shard: f.shard,
                shards: n,
                first: first.clone(),
                second: path.clone(),
            });
        }
    }
    let missing: Vec<usize> = (0..n).filter(|k| !by_shard.contains_key(k)).collect();
    if let Some(&k) = missing.first() {
        return Err(ShardError::Missing {
            command: shard_command(reference, k),
            shards: missing,
            of: n,
        });
    }
    // Every shard once, each its partition block: the runs cover 0..R once.
    // Checked again here, the report relies on it.
    let mut covered = vec![0u32; reference.total_runs];
    for (path, f) in &files {
        for &k in &f.run_indices {
            match covered.get_mut(k) {
                Some(c) => *c += 1,
                None => {
                    return Err(ShardError::Inconsistent {
                        path: path.clone(),
                        what: format!("run {k} of a sweep of {} runs", reference.total_runs),
                    });
                }
            }
        }
    }
    if let Some(k) = covered.iter().position(|&c| c != 1) {
        return Err(ShardError::Inconsistent {
            path: ref_path.clone(),
            what: format!("run {k} is held {} times by the shards", covered[k]),
        });
    }
    let (engines, engines_text) = (reference.engines.clone(), reference.engines_text.clone());
    let parts: Vec<SweepPart> = files.into_iter().map(|(_, f)| f.sweep).collect();
    let sweep = Sweep::from_parts(parts).ok_or(ShardError::NoFiles { args: Vec::new() })?;
    Ok(Merged {
        sweep,
        engines,
        engines_text,
        shards: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocks of every (R, N) cover 0..R once, in order, sizes within one.
    #[test]
    fn blocks_partition_the_runs() {
        for runs in 0..40 {
            for shards in 1..12 {
                let blocks: Vec<Range<usize>> =
                    (0..shards).map(|k| shard_runs(runs, k, shards)).collect();
                let all: Vec<usize> = blocks.iter().cloned().flatten().collect();
                assert_eq!(all, (0..runs).collect::<Vec<_>>(), "{runs} {shards}");
                let sizes: Vec<usize> = blocks.iter().map(|b| b.len()).collect();
                let (lo, hi) = (sizes.iter().min(), sizes.iter().max());
                assert!(hi.zip(lo).is_some_and(|(h, l)| h - l <= 1), "{sizes:?}");
            }
        }
        assert_eq!(shard_runs(200, 3, 8), 75..100);
        assert_eq!(shard_runs(10, 0, 0), 0..0);
        assert_eq!(shard_runs(usize::MAX, 1, 2).end, usize::MAX);
    }

    #[test]
    fn fingerprint_covers_spec_and_options() {
        let o = serde_json::json!({"runs": 10, "seed": 1});
        let a = fingerprint(b"name: x\n", &o);
        assert_eq!(a.len(), 64);
        assert_eq!(a, fingerprint(b"name: x\n", &o));
        assert_ne!(a, fingerprint(b"name: y\n", &o));
        assert_ne!(
            a,
            fingerprint(b"name: x\n", &serde_json::json!({"runs": 10, "seed": 2}))
        );
    }
}
