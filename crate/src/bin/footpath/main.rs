//! `footpath`: the native CLI. It is native-only; on wasm32 it is an empty program so that
//! `cargo test --target wasm32-unknown-unknown` can build every target.
#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
