//! The same wasm API tests in headless Chromium (CHROMEDRIVER=/usr/bin/chromedriver).
#![cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
include!("common/wasm.rs");
