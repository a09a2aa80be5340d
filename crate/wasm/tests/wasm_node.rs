//! wasm API tests run in Node by wasm-bindgen-test-runner.
#![cfg(target_arch = "wasm32")]
include!("common/wasm.rs");
