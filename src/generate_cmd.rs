//! `hydrac generate`: the compiled crate of a spec, written, checked fresh (`--check`) or measured (`--stats`).

use std::path::PathBuf;
use std::process::ExitCode;

use crate::load::{emit, load_checked, load_dynamics};

/// Where a crate written to `dir` finds hydrac-core (which is not
/// published), so it builds where it is written: inside this checkout of
/// hydrac a workspace member with a relative path (`generated/<name>/`
/// reads `../../core`, wherever the checkout is), elsewhere stand-alone
/// with this checkout's `core/` by its absolute path. `(path, inside)`.
fn core_path_for(dir: &std::path::Path) -> (String, bool) {
    use std::path::{Component, Path};
    // `p` absolute, its longest existing ancestor resolved (symlinks), the
    // rest (what is to be created) with `.` and `..` applied.
    fn resolved(p: &Path) -> PathBuf {
        let p = std::env::current_dir().map_or_else(|_| p.to_path_buf(), |cwd| cwd.join(p));
        let mut base = p.as_path();
        let mut rest = Vec::new();
        let mut out = loop {
            if let Ok(c) = base.canonicalize() {
                break c;
            }
            match (base.parent(), base.file_name()) {
                (Some(parent), Some(name)) => {
                    rest.push(name.to_os_string());
                    base = parent;
                }
                _ => break p.clone(),
            }
        };
        for name in rest.iter().rev() {
            match Path::new(name).components().next() {
                Some(Component::ParentDir) => {
                    out.pop();
                }
                Some(Component::CurDir) | None => {}
                Some(_) => out.push(name),
            }
        }
        out
    }
    let root = resolved(Path::new(env!("CARGO_MANIFEST_DIR")));
    let dir = resolved(dir);
    match dir.strip_prefix(&root) {
        Ok(inside) => (
            format!("{}core", "../".repeat(inside.components().count())),
            true,
        ),
        Err(_) => (
            root.join("core").to_string_lossy().replace('\\', "/"),
            false,
        ),
    }
}

/// `hydrac generate`: exit 0, 1 for an invalid spec or (with `--check`) a
/// stale crate, 2 for I/O errors.
pub(crate) fn generate(
    path: &std::path::Path,
    out: Option<PathBuf>,
    check: bool,
    stats: bool,
    model_only: bool,
    ffi: bool,
) -> ExitCode {
    if ffi && model_only {
        eprintln!(
            "error: --ffi wraps the controllers, which --only model does not generate: drop one of them"
        );
        return ExitCode::from(2);
    }
    use hydrac_codegen::krate::{Home, stats_all};
    use hydrac_codegen::{CrateInput, generate_crate};
    let g = if model_only {
        match load_dynamics(path) {
            Ok(d) => d.generator_input(),
            Err(code) => return code,
        }
    } else {
        let checked = match load_checked(path) {
            Ok(c) => c,
            Err(code) => return code,
        };
        match hydrac_spec::controller_params::generator_input(&checked) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    };
    let model = &g.model;
    let name = g.name.as_str();
    let default_dir = PathBuf::from("generated").join(name);
    let dir = out.unwrap_or_else(|| default_dir.clone());
    // The command as a user in this directory would type it, so the header
    // does not depend on how the path was spelled.
    let mut spec_arg = path.to_path_buf();
    if let Ok(cwd) = std::env::current_dir()
        && let Ok(rel) = path.strip_prefix(&cwd)
    {
        spec_arg = rel.to_path_buf();
    }
    let slash = |p: &std::path::Path| {
        let mut s = String::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::RootDir => s.push('/'),
                c => {
                    if !s.is_empty() && !s.ends_with('/') {
                        s.push('/');
                    }
                    s.push_str(&c.as_os_str().to_string_lossy());
                }
            }
        }
        s
    };
    let mut command = format!("hydrac generate {}", slash(&spec_arg));
    if slash(&dir) != slash(&default_dir) {
        command.push_str(&format!(" -o {}", slash(&dir)));
    }
    let (core, inside) = core_path_for(&dir);
    let input = CrateInput {
        name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        controllers: &g.controllers,
        home: if inside {
            Home::Workspace { core: &core }
        } else {
            Home::Standalone { core: &core }
        },
        plant: g.plant,
    };
    let krate = match generate_crate(model, &input) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if stats {
        let rows = match stats_all(model) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        let mut text = format!(
            "{name}: operations per function (traced = direct engine; folded = constants \
             folded, snapped, simplified, no CSE; emitted = folded + CSE + DCE)\n\
             {:<20} {:>7} {:>7} {:>7} | emitted: {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
            "function", "traced", "folded", "emitted", "add", "mul", "div", "sqrt", "trig", "other"
        );
        let row = |name: &str,
                   traced: hydrac_codegen::OpCounts,
                   folded: hydrac_codegen::OpCounts,
                   e: hydrac_codegen::OpCounts| {
            format!(
                "{:<20} {:>7} {:>7} {:>7} |          {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
                name,
                traced.total(),
                folded.total(),
                e.total(),
                e.add,
                e.mul,
                e.div,
                e.sqrt,
                e.trig,
                e.other
            )
        };
        for r in &rows {
            text.push_str(&row(r.function.name(), r.traced, r.folded, r.emitted));
        }
        let crows = match hydrac_codegen::krate::controller_stats_all(model, &g.controllers) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        for r in &crows {
            let name = format!("{}::{}", r.variant.name(), r.function.name());
            text.push_str(&row(&name, r.traced, r.folded, r.emitted));
        }
        let snapped: usize = rows.iter().map(|r| r.snapped).sum::<usize>()
            + crows.iter().map(|r| r.snapped).sum::<usize>();
        text.push_str(&format!(
            "constants snapped to 0 or ±1 (|c| or |c ∓ 1| < 1e-15): {snapped}\n"
        ));
        emit(&text);
    }
    // The C ABI: `<dir>-ffi/`, with --ffi or when it exists (so a committed
    // FFI crate is kept and checked fresh by the same command).
    let ffi_dir = {
        let mut base = dir.file_name().unwrap_or_default().to_os_string();
        base.push("-ffi");
        dir.with_file_name(base)
    };
    let with_ffi = ffi || (!model_only && ffi_dir.join("Cargo.toml").is_file());
    let mut files: Vec<(PathBuf, &str, &str)> = krate
        .files
        .iter()
        .map(|f| (dir.join(f.path), f.path, f.contents.as_str()))
        .collect();
    let ffi_crate = if with_ffi {
        let main_crate = format!(
            "../{}",
            dir.file_name().unwrap_or_default().to_string_lossy()
        );
        let (ffi_core, ffi_inside) = core_path_for(&ffi_dir);
        let ffi_command = if command.contains(" --ffi") {
            command.clone()
        } else {
            format!("{command} --ffi")
        };
        let variants: Vec<_> = g.controllers.iter().map(|c| c.variant).collect();
        let input = hydrac_codegen::ffi::FfiInput {
            name,
            description: g.description.as_deref(),
            command: &ffi_command,
            joints: &g.joints,
            variants: &variants,
            main_crate: &main_crate,
            core: &ffi_core,
            standalone: !ffi_inside,
        };
        match hydrac_codegen::ffi::generate_ffi_crate(&input) {
            Ok(k) => Some(k),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    } else {
        None
    };
    if let Some(k) = &ffi_crate {
        files.extend(
            k.files
                .iter()
                .map(|f| (ffi_dir.join(&f.path), f.path.as_str(), f.contents.as_str())),
        );
    }
    if check {
        let stale: Vec<String> = files
            .iter()
            .filter(|(target, _, contents)| {
                std::fs::read_to_string(target).ok().as_deref() != Some(*contents)
            })
            .map(|(target, _, _)| target.display().to_string())
            .collect();
        let checked = if with_ffi {
            format!("{} and {}", dir.display(), ffi_dir.display())
        } else {
            dir.display().to_string()
        };
        if stale.is_empty() {
            emit(&format!("{checked}: up to date\n"));
            return ExitCode::SUCCESS;
        }
        let again = if with_ffi && !command.contains(" --ffi") {
            format!("{command} --ffi")
        } else {
            command.clone()
        };
        eprintln!(
            "error: {checked} is stale ({} differ): run `{again}` and commit",
            stale.join(", ")
        );
        return ExitCode::from(1);
    }
    for (target, _, contents) in &files {
        if std::fs::read_to_string(target).ok().as_deref() == Some(*contents) {
            continue;
        }
        let written = target
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(target, contents));
        if let Err(e) = written {
            eprintln!("error: cannot write {}: {e}", target.display());
            return ExitCode::from(2);
        }
    }
    emit(&format!(
        "wrote {} (crate {}, {} model functions, {} controllers)\n",
        dir.display(),
        krate.package,
        krate.functions.len(),
        krate.controllers.len()
    ));
    if let Some(k) = &ffi_crate {
        emit(&format!(
            "wrote {} (crate {}: lib{}.a, lib{}.so, {})\n",
            ffi_dir.display(),
            k.package,
            k.library,
            k.library,
            hydrac_codegen::ffi::header_path(name)
        ));
    }
    ExitCode::SUCCESS
}
