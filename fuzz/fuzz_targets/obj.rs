//! Fuzzes the obj loader from bytes (see `potroll::fuzzing`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    potroll::io::fuzzing::load("obj", data);
});
