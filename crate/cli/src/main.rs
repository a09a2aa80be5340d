//! `footpath`: the native CLI (crate `footpath-cli`). It is native-only; on wasm32 it is an empty program so that
//! `cargo test --target wasm32-unknown-unknown` can build every target.
#[cfg(not(target_arch = "wasm32"))]
mod args;
#[cfg(not(target_arch = "wasm32"))]
mod arrow_out;
#[cfg(not(target_arch = "wasm32"))]
mod commands;
#[cfg(not(target_arch = "wasm32"))]
mod inputs;
#[cfg(not(target_arch = "wasm32"))]
mod overrides;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    use clap::Parser;
    restore_default_sigpipe();
    let cli = args::Cli::parse();
    let strict = cli.strict;
    match commands::run(cli) {
        Ok(()) if strict && inputs::warnings_reported() > 0 => {
            eprintln!(
                "error: --strict: {} warnings (above)",
                inputs::warnings_reported()
            );
            std::process::ExitCode::from(3)
        }
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Rust ignores SIGPIPE, so `footpath eval | head` would panic in `println!` when `head` exits. Like other
/// command-line tools, end quietly instead: restore the default action.
#[cfg(unix)]
fn restore_default_sigpipe() {
    extern "C" {
        fn signal(signum: i32, handler: usize) -> usize;
    }
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: setting a signal's disposition to the default is async-signal-safe and has no preconditions.
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

#[cfg(all(not(unix), not(target_arch = "wasm32")))]
fn restore_default_sigpipe() {}

#[cfg(target_arch = "wasm32")]
fn main() {}
