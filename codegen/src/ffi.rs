//! The C ABI of a generated crate: the sibling crate `generated/<name>-ffi/`
//! (`staticlib` + `cdylib` + `rlib`) with `extern "C"` init/reset/step
//! functions over `#[repr(C)]` records, and its C header, emitted together
//! from the same numbers (joint count, state size, names), so the two cannot
//! disagree and no header tool (cbindgen) is needed at build or CI time.
//!
//! The Rust side is a fixed template around the generated crate's
//! controllers (`hydrac_<name>::C1`, …): the law itself is not restated.

use core::mem::size_of;

use hydrac_core::arc::{ArcController, ArcVariant};

use crate::controller_emit::variant_names;
use crate::emit::wrap;
use crate::krate::{GenerateError, header as banner, toml_string};

/// One file of a generated FFI crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FfiFile {
    /// Path relative to the crate directory, `/`-separated.
    pub path: String,
    /// The file's text.
    pub contents: String,
}

/// Bytes of the header word the FFI crate puts before the controller in
/// the caller's state buffer (a marker of initialization).
const MAGIC_BYTES: usize = 8;

/// What the FFI crate needs besides the joint count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FfiInput<'a> {
    /// The spec's `name`: the crate is `hydrac-<name>-ffi`, the C prefix
    /// `hydrac_<name>_` (lower case, `-` as `_`).
    pub name: &'a str,
    /// The spec's description, if any (the header's first comment).
    pub description: Option<&'a str>,
    /// The command that regenerates the crate (`hydrac generate <spec> --ffi`).
    pub command: &'a str,
    /// Joint names in model order.
    pub joints: &'a [String],
    /// The controllers of the generated crate, in its order.
    pub variants: &'a [ArcVariant],
    /// Path of the generated crate (`hydrac-<name>`), relative to the FFI
    /// crate's directory or absolute.
    pub main_crate: &'a str,
    /// Path of hydrac-core's directory, relative or absolute.
    pub core: &'a str,
    /// Built outside hydrac's workspace: the crate carries its own profiles
    /// (`panic = "abort"`, no debug info for the long generated functions).
    pub standalone: bool,
}

/// A generated FFI crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFfi {
    /// The Cargo package name (`hydrac-<name>-ffi`).
    pub package: String,
    /// The library's file stem (`hydrac_<name>_ffi`: `libhydrac_<name>_ffi.a`).
    pub library: String,
    /// The files, in a fixed order: `Cargo.toml`, `src/lib.rs`,
    /// `src/abi.rs`, `include/hydrac_<name>.h`.
    pub files: Vec<FfiFile>,
}

impl GeneratedFfi {
    /// The file at `path`, if generated.
    pub fn file(&self, path: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|f| f.path == path)
            .map(|f| f.contents.as_str())
    }
}

/// Bytes of the caller-allocated state of one controller of `dof` joints:
/// the initialization marker and `ArcController<dof, _>` (a generated
/// engine is a zero-sized type), a multiple of 8. The FFI crate asserts at
/// compile time that its controller fits.
pub fn state_bytes(dof: usize) -> Result<usize, GenerateError> {
    fn bytes<const N: usize>() -> usize {
        (MAGIC_BYTES + size_of::<ArcController<N, ()>>()).next_multiple_of(8)
    }
    Ok(match dof {
        1 => bytes::<1>(),
        2 => bytes::<2>(),
        3 => bytes::<3>(),
        4 => bytes::<4>(),
        5 => bytes::<5>(),
        6 => bytes::<6>(),
        7 => bytes::<7>(),
        8 => bytes::<8>(),
        9 => bytes::<9>(),
        10 => bytes::<10>(),
        11 => bytes::<11>(),
        12 => bytes::<12>(),
        n => return Err(GenerateError::UnsupportedDof(n)),
    })
}

/// The C identifier of a spec name: lower case, `-` as `_`.
pub fn c_name(name: &str) -> String {
    name.to_ascii_lowercase().replace('-', "_")
}

/// The header's path inside the FFI crate: `include/hydrac_<name>.h`.
pub fn header_path(name: &str) -> String {
    format!("include/hydrac_{}.h", c_name(name))
}

/// Generates `generated/<name>-ffi/`.
pub fn generate_ffi_crate(input: &FfiInput<'_>) -> Result<GeneratedFfi, GenerateError> {
    let dof = input.joints.len();
    let size = state_bytes(dof)?;
    let main_package = format!(
        "hydrac-{}",
        input.name.to_ascii_lowercase().replace('_', "-")
    );
    let package = format!("{main_package}-ffi");
    let library = package.replace('-', "_");
    let header_file = header_path(input.name);
    Ok(GeneratedFfi {
        files: vec![
            FfiFile {
                path: "Cargo.toml".into(),
                contents: cargo_toml(input, &package, &main_package, &library),
            },
            FfiFile {
                path: "src/lib.rs".into(),
                contents: lib_rs(input, &main_package, &library, &header_file),
            },
            FfiFile {
                path: "src/abi.rs".into(),
                contents: abi_rs(input, &main_package, size),
            },
            FfiFile {
                path: header_file.clone(),
                contents: header(input, &library, size),
            },
        ],
        package,
        library,
    })
}

fn cargo_toml(input: &FfiInput<'_>, package: &str, main_package: &str, library: &str) -> String {
    let profile = if input.standalone {
        format!(
            "\n\
             # Built on its own: a panic (none is reachable in the step) aborts, and\n\
             # the generated crate's long straight-line functions get no debug info\n\
             # (rustc's stack overflows emitting it).\n\
             [profile.dev]\n\
             panic = \"abort\"\n\
             \n\
             [profile.release]\n\
             panic = \"abort\"\n\
             \n\
             [profile.dev.package.{main_package}]\n\
             debug = false\n"
        )
    } else {
        String::new()
    };
    format!(
        "{header}\n\
         [package]\n\
         name = \"{package}\"\n\
         description = \"C ABI (static and shared library, C header) of the generated controllers of `{name}` (hydrac)\"\n\
         edition = \"2024\"\n\
         version = \"{version}\"\n\
         license = \"{license}\"\n\
         rust-version = \"{rust}\"\n\
         publish = false\n\
         \n\
         [lib]\n\
         name = \"{library}\"\n\
         # staticlib: lib{library}.a for C firmware, S-functions, PLC runtimes;\n\
         # cdylib: lib{library}.so; rlib: Rust tests call the same functions.\n\
         crate-type = [\"staticlib\", \"cdylib\", \"rlib\"]\n\
         doctest = false\n\
         \n\
         [dependencies]\n\
         {main_package} = {{ path = {main} }}\n\
         hydrac-core = {{ path = {core} }}\n\
         {profile}",
        header = banner(input.command, "#"),
        name = input.name,
        version = env!("CARGO_PKG_VERSION"),
        license = env!("CARGO_PKG_LICENSE"),
        rust = env!("CARGO_PKG_RUST_VERSION"),
        main = toml_string(input.main_crate),
        core = toml_string(input.core),
    )
}

fn lib_rs(input: &FfiInput<'_>, main_package: &str, library: &str, header_file: &str) -> String {
    let krate = main_package.replace('-', "_");
    format!(
        "{banner}\
         \n\
         //! C ABI of the generated controllers of `{name}` ([`{krate}`]): `extern \"C\"`\n\
         //! init/reset/step functions over `#[repr(C)]` records ([`abi`]), declared for C\n\
         //! in `{header_file}` (generated with them from the same numbers).\n\
         //! Built as `lib{library}.a` (static) and `lib{library}.so` (shared); docs/ffi.md\n\
         //! of hydrac tells how to link and call them.\n\
         //!\n\
         //! At the boundary every pointer is checked for null and alignment, every\n\
         //! input number for finiteness and the caller's state for initialization\n\
         //! before the controller runs; a failed check returns its status code,\n\
         //! leaves the state unchanged and writes closed valves. Nothing allocates.\n\
         //! The step is the generated straight-line code, which has no operation\n\
         //! that can panic; were one to panic, Rust aborts the process at the\n\
         //! `extern \"C\"` boundary: it never unwinds into C. All `unsafe` code is in\n\
         //! [`abi`]: the raw-pointer reads and writes after those checks, and the\n\
         //! `extern \"C\"` functions that forward their pointers.\n\
         #![warn(missing_docs)]\n\
         #![deny(unsafe_op_in_unsafe_fn)]\n\
         \n\
         // The names are the C header's, and the formatting the generator's (one\n\
         // text for every spec name's length), not rustfmt's.\n\
         #[allow(non_camel_case_types)]\n\
         #[rustfmt::skip]\n\
         pub mod abi;\n\
         \n\
         pub use abi::*;\n",
        banner = banner(input.command, "//"),
        name = input.name,
    )
}

fn abi_rs(input: &FfiInput<'_>, main_package: &str, size: usize) -> String {
    let c = format!("hydrac_{}", c_name(input.name));
    let krate = main_package.replace('-', "_");
    let upper = c.to_ascii_uppercase();
    let mut s = format!(
        "{banner}\
         \n\
         //! The records, status codes and `extern \"C\"` functions of `{name}`'s\n\
         //! controllers, with the checks before every access (see the crate docs).\n\
         \n\
         use hydrac_core::{{Command, Controller, Measurement, Reference}};\n\
         use {krate}::DOF;\n\
         \n\
         /// Status: done.\n\
         pub const HYDRAC_OK: i32 = 0;\n\
         /// Status: a pointer argument was null; nothing was read or written.\n\
         pub const HYDRAC_NULL_POINTER: i32 = 1;\n\
         /// Status: a pointer argument was not aligned for its record.\n\
         pub const HYDRAC_MISALIGNED: i32 = 2;\n\
         /// Status: a measurement or reference number was NaN or infinite.\n\
         pub const HYDRAC_NON_FINITE_INPUT: i32 = 3;\n\
         /// Status: the state was not written by the controller's `init`.\n\
         pub const HYDRAC_NOT_INITIALIZED: i32 = 4;\n\
         \n\
         /// What the controller receives every control period (`hydrac_core::Measurement`);\n\
         /// arrays in the order of [`{krate}::JOINTS`].\n\
         #[repr(C)]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         pub struct {c}_measurement {{\n\
         \x20   /// Sampling instant, s.\n\
         \x20   pub time: f64,\n\
         \x20   /// Joint positions from the encoders, rad or m.\n\
         \x20   pub q: [f64; DOF],\n\
         \x20   /// Head-chamber (cap-end) pressures, Pa (gauge).\n\
         \x20   pub p_head: [f64; DOF],\n\
         \x20   /// Rod-chamber (annulus) pressures, Pa (gauge).\n\
         \x20   pub p_rod: [f64; DOF],\n\
         }}\n\
         \n\
         /// The desired joint motion at the same instant (`hydrac_core::Reference`).\n\
         #[repr(C)]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         pub struct {c}_reference {{\n\
         \x20   /// Desired position, rad or m.\n\
         \x20   pub q: [f64; DOF],\n\
         \x20   /// Desired velocity, rad/s or m/s.\n\
         \x20   pub qd: [f64; DOF],\n\
         \x20   /// Desired acceleration, rad/s² or m/s².\n\
         \x20   pub qdd: [f64; DOF],\n\
         \x20   /// Desired jerk, rad/s³ or m/s³.\n\
         \x20   pub qddd: [f64; DOF],\n\
         }}\n\
         \n\
         /// Spool commands in [−1, 1] (`hydrac_core::Command`, saturated); zero closes a valve.\n\
         #[repr(C)]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         pub struct {c}_command {{\n\
         \x20   /// Head-valve spools: > 0 supply → head, < 0 head → tank.\n\
         \x20   pub u_head: [f64; DOF],\n\
         \x20   /// Rod-valve spools: > 0 rod → tank, < 0 supply → rod.\n\
         \x20   pub u_rod: [f64; DOF],\n\
         }}\n\
         \n\
         /// Bytes of every controller's state record (`{upper}_STATE_SIZE` in the header).\n\
         pub const STATE_SIZE: usize = {size};\n\
         \n\
         /// Marks a state written by `init` (\"hydrac\", layout 1).\n\
         const MAGIC: u64 = 0x6879_6472_6163_0001;\n\
         \n\
         /// What a caller's state record holds once initialized.\n\
         #[repr(C)]\n\
         struct Slot<C> {{\n\
         \x20   magic: u64,\n\
         \x20   controller: C,\n\
         }}\n\
         \n\
         /// `Ok` when `p` may be dereferenced as far as can be checked: non-null, aligned.\n\
         fn checked<T>(p: *const T) -> Result<(), i32> {{\n\
         \x20   if p.is_null() {{\n\
         \x20       Err(HYDRAC_NULL_POINTER)\n\
         \x20   }} else if !p.is_aligned() {{\n\
         \x20       Err(HYDRAC_MISALIGNED)\n\
         \x20   }} else {{\n\
         \x20       Ok(())\n\
         \x20   }}\n\
         }}\n\
         \n\
         /// The record at `p`, copied.\n\
         ///\n\
         /// # Safety\n\
         ///\n\
         /// `p` is null or points to a readable `T`.\n\
         unsafe fn read<T: Copy>(p: *const T) -> Result<T, i32> {{\n\
         \x20   checked(p)?;\n\
         \x20   // SAFETY: non-null and aligned (checked), readable (the caller's contract);\n\
         \x20   // the records are plain f64s, so any bits are a value.\n\
         \x20   Ok(unsafe {{ p.read() }})\n\
         }}\n\
         \n\
         /// The measurement, if every number is finite.\n\
         fn measurement(m: &{c}_measurement) -> Result<Measurement<DOF>, i32> {{\n\
         \x20   let m = Measurement {{\n\
         \x20       time: m.time,\n\
         \x20       q: m.q,\n\
         \x20       p_head: m.p_head,\n\
         \x20       p_rod: m.p_rod,\n\
         \x20   }};\n\
         \x20   if m.is_finite() {{\n\
         \x20       Ok(m)\n\
         \x20   }} else {{\n\
         \x20       Err(HYDRAC_NON_FINITE_INPUT)\n\
         \x20   }}\n\
         }}\n\
         \n\
         /// The reference, if every number is finite.\n\
         fn reference(r: &{c}_reference) -> Result<Reference<DOF>, i32> {{\n\
         \x20   let all = [r.q, r.qd, r.qdd, r.qddd];\n\
         \x20   if all.iter().flatten().all(|v| v.is_finite()) {{\n\
         \x20       Ok(Reference {{\n\
         \x20           q: r.q,\n\
         \x20           qd: r.qd,\n\
         \x20           qdd: r.qdd,\n\
         \x20           qddd: r.qddd,\n\
         \x20       }})\n\
         \x20   }} else {{\n\
         \x20       Err(HYDRAC_NON_FINITE_INPUT)\n\
         \x20   }}\n\
         }}\n\
         \n\
         /// The controller in an initialized state record.\n\
         ///\n\
         /// # Safety\n\
         ///\n\
         /// `state` is null or points to a readable and writable state record of\n\
         /// this controller, not accessed elsewhere during the call.\n\
         unsafe fn controller<'a, C>(state: *mut Slot<C>) -> Result<&'a mut C, i32> {{\n\
         \x20   checked(state.cast_const())?;\n\
         \x20   // SAFETY: non-null, aligned, readable; the marker word is read first and\n\
         \x20   // alone, any bits are a u64.\n\
         \x20   if unsafe {{ (&raw const (*state).magic).read() }} != MAGIC {{\n\
         \x20       return Err(HYDRAC_NOT_INITIALIZED);\n\
         \x20   }}\n\
         \x20   // SAFETY: `ffi_init` wrote this controller (the marker), and the caller\n\
         \x20   // lends it to this call alone.\n\
         \x20   Ok(unsafe {{ &mut (*state).controller }})\n\
         }}\n\
         \n\
         /// Writes `controller` with the marker into `state`.\n\
         ///\n\
         /// # Safety\n\
         ///\n\
         /// `state` is null or points to a writable state record of this controller\n\
         /// (its size and alignment bound `Slot<C>`: the layout checks below).\n\
         unsafe fn ffi_init<C>(state: *mut Slot<C>, controller: C) -> i32 {{\n\
         \x20   if let Err(code) = checked(state.cast_const()) {{\n\
         \x20       return code;\n\
         \x20   }}\n\
         \x20   let slot = Slot {{\n\
         \x20       magic: MAGIC,\n\
         \x20       controller,\n\
         \x20   }};\n\
         \x20   // SAFETY: non-null and aligned (checked), writable (the caller's contract).\n\
         \x20   unsafe {{ state.write(slot) }};\n\
         \x20   HYDRAC_OK\n\
         }}\n\
         \n\
         /// `Controller::reset` from the measurement at `m`, after the checks.\n\
         ///\n\
         /// # Safety\n\
         ///\n\
         /// As [`controller`] for `state`; `m` is null or points to a readable record.\n\
         unsafe fn ffi_reset<C: Controller<DOF>>(\n\
         \x20   state: *mut Slot<C>,\n\
         \x20   m: *const {c}_measurement,\n\
         ) -> i32 {{\n\
         \x20   // SAFETY: the caller's contract, forwarded.\n\
         \x20   let run = || unsafe {{\n\
         \x20       let m = measurement(&read(m)?)?;\n\
         \x20       controller(state)?.reset(&m);\n\
         \x20       Ok(())\n\
         \x20   }};\n\
         \x20   run().err().unwrap_or(HYDRAC_OK)\n\
         }}\n\
         \n\
         /// `Controller::step`, after the checks, its command written to `out`\n\
         /// (closed valves when a check fails).\n\
         ///\n\
         /// # Safety\n\
         ///\n\
         /// As [`controller`] for `state`; `m` and `r` are null or point to readable\n\
         /// records, `out` is null or points to a writable one.\n\
         unsafe fn ffi_step<C: Controller<DOF>>(\n\
         \x20   state: *mut Slot<C>,\n\
         \x20   m: *const {c}_measurement,\n\
         \x20   r: *const {c}_reference,\n\
         \x20   out: *mut {c}_command,\n\
         ) -> i32 {{\n\
         \x20   if let Err(code) = checked(out.cast_const()) {{\n\
         \x20       return code;\n\
         \x20   }}\n\
         \x20   // SAFETY: the caller's contract, forwarded.\n\
         \x20   let run = || unsafe {{\n\
         \x20       let m = measurement(&read(m)?)?;\n\
         \x20       let r = reference(&read(r)?)?;\n\
         \x20       Ok(controller(state)?.step(&m, &r).0)\n\
         \x20   }};\n\
         \x20   let (command, code) = match run() {{\n\
         \x20       Ok(c) => (c, HYDRAC_OK),\n\
         \x20       Err(code) => (Command::CLOSED, code),\n\
         \x20   }};\n\
         \x20   let command = {c}_command {{\n\
         \x20       u_head: command.u_head,\n\
         \x20       u_rod: command.u_rod,\n\
         \x20   }};\n\
         \x20   // SAFETY: non-null and aligned (checked), writable (the caller's contract).\n\
         \x20   unsafe {{ out.write(command) }};\n\
         \x20   code\n\
         }}\n",
        banner = banner(input.command, "//"),
        name = input.name,
    );
    let words = size / 8;
    for &v in input.variants {
        let (module, _, ty) = variant_names(v);
        let st = format!("{c}_{module}_state");
        let f = format!("{c}_{module}");
        s.push_str(&format!(
            "\n\
             /// The state of controller `{module}` ([`{krate}::{ty}`]), opaque: allocated\n\
             /// by the caller ([`STATE_SIZE`] bytes, 8-aligned; no heap), written by\n\
             /// [`{f}_init`].\n\
             #[repr(C)]\n\
             pub struct {st} {{\n\
             \x20   _private: [u64; {words}],\n\
             }}\n\
             \n\
             const _: () = assert!(\n\
             \x20   size_of::<Slot<{krate}::{ty}>>() <= size_of::<{st}>()\n\
             \x20       && align_of::<Slot<{krate}::{ty}>>() <= align_of::<{st}>(),\n\
             \x20   \"{st} does not hold the controller: run `{command}`\"\n\
             );\n\
             \n\
             /// Writes controller `{module}` at rest at mid-range into `state`\n\
             /// ([`{krate}::{module}::controller`]); then call [`{f}_reset`] with a\n\
             /// measurement at rest. Returns a `HYDRAC_*` status.\n\
             ///\n\
             /// # Safety\n\
             ///\n\
             /// `state` is null or points to a writable `{st}`.\n\
             #[unsafe(no_mangle)]\n\
             pub unsafe extern \"C\" fn {f}_init(state: *mut {st}) -> i32 {{\n\
             \x20   // SAFETY: the caller's contract; the record holds a `Slot` (checked above).\n\
             \x20   unsafe {{ ffi_init(state.cast(), {krate}::{module}::controller()) }}\n\
             }}\n\
             \n\
             /// Re-initializes every internal state of the controller from a\n\
             /// measurement taken at rest (`Controller::reset`). Returns a `HYDRAC_*`\n\
             /// status; on any but `HYDRAC_OK` the state is unchanged.\n\
             ///\n\
             /// # Safety\n\
             ///\n\
             /// `state` is null or points to a `{st}` used by this call alone; `m` is\n\
             /// null or points to a readable record.\n\
             #[unsafe(no_mangle)]\n\
             pub unsafe extern \"C\" fn {f}_reset(\n\
             \x20   state: *mut {st},\n\
             \x20   m: *const {c}_measurement,\n\
             ) -> i32 {{\n\
             \x20   // SAFETY: the caller's contract, forwarded.\n\
             \x20   unsafe {{ ffi_reset::<{krate}::{ty}>(state.cast(), m) }}\n\
             }}\n\
             \n\
             /// One control period (`Controller::step`): the spool commands into `out`.\n\
             /// Returns a `HYDRAC_*` status; on any but `HYDRAC_OK` the state is\n\
             /// unchanged and `out` (if not null) holds closed valves.\n\
             ///\n\
             /// # Safety\n\
             ///\n\
             /// `state` is null or points to a `{st}` used by this call alone; `m` and\n\
             /// `r` are null or point to readable records, `out` to a writable one.\n\
             #[unsafe(no_mangle)]\n\
             pub unsafe extern \"C\" fn {f}_step(\n\
             \x20   state: *mut {st},\n\
             \x20   m: *const {c}_measurement,\n\
             \x20   r: *const {c}_reference,\n\
             \x20   out: *mut {c}_command,\n\
             ) -> i32 {{\n\
             \x20   // SAFETY: the caller's contract, forwarded.\n\
             \x20   unsafe {{ ffi_step::<{krate}::{ty}>(state.cast(), m, r, out) }}\n\
             }}\n",
            command = input.command,
        ));
    }
    s
}

fn header(input: &FfiInput<'_>, library: &str, size: usize) -> String {
    let c = format!("hydrac_{}", c_name(input.name));
    let upper = c.to_ascii_uppercase();
    let dof = input.joints.len();
    let mut s = format!(
        "/* @generated by `{command}`.\n \
         * Do not edit: change the spec or hydrac-codegen and run that command again.\n \
         *\n",
        command = input.command
    );
    let mut about = format!(
        "C interface of the generated controllers of the manipulator `{}`",
        input.name
    );
    match input.description {
        Some(d) if !d.trim().is_empty() => {
            about.push_str(": ");
            about.push_str(d.trim());
        }
        _ => about.push('.'),
    }
    for line in wrap(&about, 74) {
        s.push_str(&format!(" * {line}\n"));
    }
    s.push_str(&format!(
        " *\n \
         * Link lib{library}.a (static, with the system libraries\n \
         * `rustc --print native-static-libs` names; Linux: -lgcc_s -lutil -lrt\n \
         * -lpthread -lm -ldl -lc) or lib{library}.so. Every array has\n \
         * {upper}_DOF entries, one per joint, in this order:\n"
    ));
    for (k, j) in input.joints.iter().enumerate() {
        s.push_str(&format!(" *   [{k}] {j}\n"));
    }
    s.push_str(&format!(
        " * SI units: rad or m, Pa (gauge), spool commands in [-1, 1].\n \
         *\n \
         * Per controller X (one of: {variants}):\n \
         *   {c}_X_state s;                 caller-allocated, no heap\n \
         *   {c}_X_init(&s);                 at rest at mid-range\n \
         *   {c}_X_reset(&s, &m);            from the first measurement, at rest\n \
         *   {c}_X_step(&s, &m, &r, &u);     once per control period\n \
         * Each returns a status: HYDRAC_OK, or an error code with the state left\n \
         * unchanged (and closed valves in u). Nothing allocates, blocks or panics.\n \
         * A state is used by one thread at a time.\n \
         */\n\
         #ifndef {upper}_H\n\
         #define {upper}_H\n\
         \n\
         #include <stdint.h>\n\
         \n\
         #ifdef __cplusplus\n\
         extern \"C\" {{\n\
         #endif\n\
         \n\
         #ifndef HYDRAC_OK\n\
         /* Status codes, shared by every hydrac header. */\n\
         #define HYDRAC_OK 0               /* done */\n\
         #define HYDRAC_NULL_POINTER 1     /* a pointer was NULL; nothing read or written */\n\
         #define HYDRAC_MISALIGNED 2       /* a pointer was not aligned for its record */\n\
         #define HYDRAC_NON_FINITE_INPUT 3 /* a measurement/reference number is NaN or inf */\n\
         #define HYDRAC_NOT_INITIALIZED 4  /* the state was not written by _init */\n\
         #endif\n\
         \n\
         /* Number of joints: the length of every array. */\n\
         #define {upper}_DOF {dof}\n\
         \n\
         /* Bytes of every controller's state record. */\n\
         #define {upper}_STATE_SIZE {size}\n\
         \n\
         /* What the controller receives every control period. */\n\
         typedef struct {c}_measurement {{\n\
         \x20   double time;        /* sampling instant, s */\n\
         \x20   double q[{dof}];        /* joint positions, rad or m */\n\
         \x20   double p_head[{dof}];   /* head-chamber (cap-end) pressures, Pa */\n\
         \x20   double p_rod[{dof}];    /* rod-chamber (annulus) pressures, Pa */\n\
         }} {c}_measurement;\n\
         \n\
         /* The desired joint motion at the same instant. */\n\
         typedef struct {c}_reference {{\n\
         \x20   double q[{dof}];        /* desired position, rad or m */\n\
         \x20   double qd[{dof}];       /* velocity, rad/s or m/s */\n\
         \x20   double qdd[{dof}];      /* acceleration, rad/s^2 or m/s^2 */\n\
         \x20   double qddd[{dof}];     /* jerk, rad/s^3 or m/s^3 */\n\
         }} {c}_reference;\n\
         \n\
         /* Spool commands in [-1, 1]; 0 closes a valve. Head valve: > 0 supply -> head,\n \
         * < 0 head -> tank. Rod valve: > 0 rod -> tank, < 0 supply -> rod. */\n\
         typedef struct {c}_command {{\n\
         \x20   double u_head[{dof}];\n\
         \x20   double u_rod[{dof}];\n\
         }} {c}_command;\n",
        variants = input
            .variants
            .iter()
            .map(|v| variant_names(*v).0)
            .collect::<Vec<_>>()
            .join(", "),
    ));
    for &v in input.variants {
        let (module, _, _) = variant_names(v);
        let st = format!("{c}_{module}_state");
        let f = format!("{c}_{module}");
        s.push_str(&format!(
            "\n\
             /* Controller {module}: state (opaque) and functions. */\n\
             typedef struct {st} {{\n\
             \x20   uint64_t _private[{words}];\n\
             }} {st};\n\
             \n\
             int32_t {f}_init({st} *state);\n\
             int32_t {f}_reset({st} *state, const {c}_measurement *m);\n\
             int32_t {f}_step({st} *state, const {c}_measurement *m,\n\
             {indent}const {c}_reference *r, {c}_command *out);\n",
            words = size / 8,
            indent = " ".repeat("int32_t ".len() + f.len() + "_step(".len()),
        ));
    }
    s.push_str(&format!(
        "\n\
         #ifdef __cplusplus\n\
         }}\n\
         #endif\n\
         \n\
         #endif /* {upper}_H */\n"
    ));
    s
}
